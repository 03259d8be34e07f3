# Random sample 11 for plan_values_test (n = 3, k = 2).
name: sample-11
time_cost: 1.3
checkpoints: [3.736, 8.436]
robots:
  - {name: r1, start: [5.06, 9.7], speed: 0.89, survival: {probability: 0.345, time: 8.436}}
  - {name: r2, start: [-2.91, 9.75], speed: 1.66, survival: {probability: 0.413, time: 8.436}}
  - {name: r3, start: [-1.47, 8.83], speed: 1.77, survival: {probability: 0.709, time: 8.436}}
destinations:
  - {name: d1, position: [3.33, -12.87], reward: 8.01}
  - {name: d2, position: [-5.7, -10.94], reward: 9.0}
  - {name: d3, position: [-6.69, -12.52], reward: 11.65}
