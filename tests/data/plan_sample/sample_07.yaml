# Random sample 7 for plan_values_test (n = 2, k = 8).
name: sample-07
time_cost: 0.487
checkpoints: [0.625, 1.3, 2.195, 3.071, 3.912, 4.644, 5.574, 6.418]
robots:
  - {name: r1, start: [-7.32, 9.59], speed: 0.72, survival: {probability: 0.474, time: 6.418}}
  - {name: r2, start: [-1.61, 7.78], speed: 1.48, survival: {probability: 0.571, time: 6.418}}
destinations:
  - {name: d1, position: [-3.52, -7.69], reward: 19.0}
  - {name: d2, position: [-3.1, -5.35], reward: 14.28}
  - {name: d3, position: [5.13, -6.74], reward: 14.21}
