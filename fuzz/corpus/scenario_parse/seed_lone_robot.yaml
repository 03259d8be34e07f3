time_cost: 0.5
checkpoints: [1, 2, 3]
robots:
  - {name: r, start: [0, 0], survival: {probability: 0.9, time: 1}}
destinations:
  - {name: a, position: [0, 0], reward: 1}
  - {name: b, position: [5, 0], reward: 9}
