checkpoints: []
robots:
  - {name: r1, start: [0, 0], failure_rate: 0.5, speed: 2}
  - {name: r2, start: [3, 4], failure_rate: 0}
destinations:
  - {name: d1, position: [1, 1], reward: 5}
