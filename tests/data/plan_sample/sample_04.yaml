# Random sample 4 for plan_values_test (n = 2, k = 5, early finishes possible).
name: sample-04
time_cost: 0.961
checkpoints: [0.464, 1.19, 2.052, 2.796, 3.585]
robots:
  - {name: r1, start: [4.69, 9.34], speed: 1.37, survival: {probability: 0.613, time: 3.585}}
  - {name: r2, start: [-4.79, 9.61], speed: 0.7, survival: {probability: 0.664, time: 3.585}}
destinations:
  - {name: d1, position: [-9.56, 6.08], reward: 9.76}
  - {name: d2, position: [7.96, 5.75], reward: 7.85}
