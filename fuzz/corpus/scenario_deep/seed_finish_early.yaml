checkpoints: [2, 4]
robots:
  - {name: r1, start: [0, 0], failure_rate: 0.2}
  - {name: r2, start: [0, 0], failure_rate: 1000}
  - {name: r3, start: [1e6, 1e6], failure_rate: 0.1}
destinations:
  - {name: d1, position: [0, 0], reward: 3}
  - {name: d2, position: [1, 0], reward: 3}
