# Random sample 8 for plan_values_test (n = 2, k = 12, early finishes possible).
name: sample-08
time_cost: 0.584
checkpoints: [0.551, 1.288, 1.934, 2.74, 3.362, 3.975, 4.713, 5.458, 6.142, 6.785, 7.605, 8.458]
robots:
  - {name: r1, start: [4.97, 13.08], speed: 1.61, survival: {probability: 0.803, time: 8.458}}
  - {name: r2, start: [-0.42, 6.52], speed: 0.68, survival: {probability: 0.887, time: 8.458}}
destinations:
  - {name: d1, position: [1.98, 3.81], reward: 13.28}
  - {name: d2, position: [8.86, 6.78], reward: 8.5}
