# Random sample 5 for plan_values_test (n = 2, k = 6).
name: sample-05
time_cost: 0.917
checkpoints: [0.393, 0.818, 1.403, 1.837, 2.33, 3.005]
robots:
  - {name: r1, start: [-2.73, 6.59], speed: 1.76, survival: {probability: 0.691, time: 3.005}}
  - {name: r2, start: [1.05, 7.39], speed: 0.74, survival: {probability: 0.673, time: 3.005}}
destinations:
  - {name: d1, position: [7.63, -5.61], reward: 10.27}
  - {name: d2, position: [8.65, -5.5], reward: 13.09}
