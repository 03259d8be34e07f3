# Random sample 12 for plan_values_test (n = 3, k = 3, early finishes possible).
name: sample-12
time_cost: 0.726
checkpoints: [2.259, 4.276, 6.882]
robots:
  - {name: r1, start: [-7.53, 10.47], speed: 0.75, survival: {probability: 0.88, time: 6.882}}
  - {name: r2, start: [7.32, 12.41], speed: 0.6, survival: {probability: 0.339, time: 6.882}}
  - {name: r3, start: [0.78, 11.99], speed: 0.99, survival: {probability: 0.731, time: 6.882}}
destinations:
  - {name: d1, position: [-10.95, 8.16], reward: 9.3}
  - {name: d2, position: [4.65, 4.65], reward: 9.82}
  - {name: d3, position: [-5.58, 7.21], reward: 13.28}
  - {name: d4, position: [-3.8, 7.6], reward: 8.62}
