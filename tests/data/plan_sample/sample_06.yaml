# Random sample 6 for plan_values_test (n = 2, k = 7, early finishes possible).
name: sample-06
time_cost: 0.358
checkpoints: [1.171, 2.368, 3.847, 5.588, 6.824, 8.096, 9.972]
robots:
  - {name: r1, start: [6.66, 7.38], speed: 0.68, survival: {probability: 0.376, time: 9.972}}
  - {name: r2, start: [1.12, 8.62], speed: 1.49, survival: {probability: 0.717, time: 9.972}}
destinations:
  - {name: d1, position: [-1.12, 7.97], reward: 19.58}
  - {name: d2, position: [-10.16, 6.36], reward: 16.88}
  - {name: d3, position: [-6.67, 4.93], reward: 18.16}
