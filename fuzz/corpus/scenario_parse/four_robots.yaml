# Four robots, four destinations, four checkpoints: a real belief tree beyond the thesis.
name: four-robots
checkpoints: [1.5, 3.0, 4.5, 6.0]
robots:
  - {name: r1, start: [-15.0, 12.0], survival: {probability: 0.6, time: 6.0}}
  - {name: r2, start: [-5.0, 12.0], survival: {probability: 0.8, time: 6.0}}
  - {name: r3, start: [5.0, 12.0], survival: {probability: 0.5, time: 6.0}}
  - {name: r4, start: [15.0, 12.0], survival: {probability: 0.9, time: 6.0}}
destinations:
  - {name: d1, position: [-15.0, 0.0], reward: 8.0}
  - {name: d2, position: [-5.0, 0.0], reward: 18.0}
  - {name: d3, position: [5.0, 0.0], reward: 14.0}
  - {name: d4, position: [15.0, 0.0], reward: 10.0}
