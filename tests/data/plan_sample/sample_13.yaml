# Random sample 13 for plan_values_test (n = 4, k = 1).
name: sample-13
time_cost: 1.324
checkpoints: [5.166]
robots:
  - {name: r1, start: [5.79, 12.45], speed: 1.47, survival: {probability: 0.77, time: 5.166}}
  - {name: r2, start: [4.89, 8.61], speed: 0.85, survival: {probability: 0.321, time: 5.166}}
  - {name: r3, start: [-5.96, 13.48], speed: 1.65, survival: {probability: 0.46, time: 5.166}}
  - {name: r4, start: [-4.19, 13.02], speed: 1.18, survival: {probability: 0.387, time: 5.166}}
destinations:
  - {name: d1, position: [9.86, -10.04], reward: 14.65}
  - {name: d2, position: [-9.94, -7.23], reward: 16.31}
  - {name: d3, position: [2.54, -8.02], reward: 8.45}
  - {name: d4, position: [4.05, -10.27], reward: 15.61}
