# Random sample 0 for plan_values_test (n = 2, k = 1, early finishes possible).
name: sample-00
time_cost: 0.929
checkpoints: [5.495]
robots:
  - {name: r1, start: [-2.73, 11.08], speed: 0.76, survival: {probability: 0.439, time: 5.495}}
  - {name: r2, start: [-6.94, 8.07], speed: 1.24, survival: {probability: 0.327, time: 5.495}}
destinations:
  - {name: d1, position: [6.39, 7.47], reward: 14.17}
  - {name: d2, position: [6.01, 8.03], reward: 13.93}
  - {name: d3, position: [-8.43, 6.17], reward: 9.97}
