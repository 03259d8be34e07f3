# Random sample 10 for plan_values_test (n = 3, k = 1, early finishes possible).
name: sample-10
time_cost: 1.177
checkpoints: [3.247]
robots:
  - {name: r1, start: [-7.7, 7.85], speed: 1.78, survival: {probability: 0.579, time: 3.247}}
  - {name: r2, start: [-7.31, 8.19], speed: 0.8, survival: {probability: 0.542, time: 3.247}}
  - {name: r3, start: [3.55, 7.92], speed: 1.51, survival: {probability: 0.534, time: 3.247}}
destinations:
  - {name: d1, position: [-6.69, 9.08], reward: 15.95}
  - {name: d2, position: [3.87, 6.66], reward: 16.98}
  - {name: d3, position: [11.2, 8.12], reward: 14.25}
  - {name: d4, position: [2.95, 6.72], reward: 7.63}
