# Random sample 1 for plan_values_test (n = 2, k = 2).
name: sample-01
time_cost: 1.151
checkpoints: [2.411, 6.683]
robots:
  - {name: r1, start: [-1.76, 7.16], speed: 1.7, survival: {probability: 0.518, time: 6.683}}
  - {name: r2, start: [-6.57, 9.37], speed: 1.27, survival: {probability: 0.442, time: 6.683}}
destinations:
  - {name: d1, position: [-6.3, -11.21], reward: 12.1}
  - {name: d2, position: [-0.15, -9.83], reward: 15.56}
