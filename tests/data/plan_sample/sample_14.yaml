# Random sample 14 for plan_values_test (n = 4, k = 2, early finishes possible).
name: sample-14
time_cost: 0.588
checkpoints: [1.806, 3.795]
robots:
  - {name: r1, start: [-2.88, 11.73], speed: 0.98, survival: {probability: 0.465, time: 3.795}}
  - {name: r2, start: [6.07, 13.53], speed: 0.96, survival: {probability: 0.533, time: 3.795}}
  - {name: r3, start: [7.78, 6.64], speed: 0.88, survival: {probability: 0.55, time: 3.795}}
  - {name: r4, start: [6.46, 13.29], speed: 1.56, survival: {probability: 0.841, time: 3.795}}
destinations:
  - {name: d1, position: [-3.38, 6.31], reward: 11.12}
  - {name: d2, position: [-3.58, 5.18], reward: 19.6}
  - {name: d3, position: [-4.56, 6.13], reward: 16.14}
  - {name: d4, position: [-8.94, 5.43], reward: 11.19}
  - {name: d5, position: [-5.89, 7.07], reward: 17.65}
