# Two robots, four destinations of different value: which two to go for, and how to hedge.
name: more-destinations-than-robots
checkpoints: [3.0, 6.0]
robots:
  - {name: r1, start: [-4.0, 12.0], survival: {probability: 0.6, time: 6.0}}
  - {name: r2, start: [4.0, 12.0], survival: {probability: 0.7, time: 6.0}}
destinations:
  - {name: a, position: [-14.0, 0.0], reward: 9.0}
  - {name: b, position: [-4.0, 0.0], reward: 14.0}
  - {name: c, position: [4.0, 0.0], reward: 16.0}
  - {name: d, position: [14.0, 0.0], reward: 11.0}
