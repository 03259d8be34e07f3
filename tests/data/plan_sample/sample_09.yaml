# Random sample 9 for plan_values_test (n = 2, k = 16).
name: sample-09
time_cost: 0.837
checkpoints: [0.555, 1.094, 1.644, 2.195, 2.695, 3.17, 3.706, 4.356, 4.927, 5.381, 6.137, 6.667, 7.071, 7.614, 8.204, 8.954]
robots:
  - {name: r1, start: [-3.46, 10.83], speed: 1.6, survival: {probability: 0.523, time: 8.954}}
  - {name: r2, start: [-3.68, 7.17], speed: 0.67, survival: {probability: 0.664, time: 8.954}}
destinations:
  - {name: d1, position: [2.44, -9.12], reward: 10.43}
  - {name: d2, position: [-10.66, -9.25], reward: 11.86}
