# Random sample 3 for plan_values_test (n = 2, k = 4).
name: sample-03
time_cost: 0.833
checkpoints: [1.559, 4.201, 7.214, 9.801]
robots:
  - {name: r1, start: [-2.22, 10.25], speed: 1.78, survival: {probability: 0.538, time: 9.801}}
  - {name: r2, start: [-7.9, 13.9], speed: 1.38, survival: {probability: 0.702, time: 9.801}}
destinations:
  - {name: d1, position: [4.92, -11.44], reward: 9.46}
  - {name: d2, position: [1.7, -13.42], reward: 17.27}
  - {name: d3, position: [7.77, -12.19], reward: 7.39}
