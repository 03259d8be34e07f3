# Three robots for two destinations: the spare robot is insurance. It shadows the others so
# that whoever survives is well placed.
name: more-robots-than-destinations
checkpoints: [4.0, 8.0]
robots:
  - {name: r1, start: [-8.0, 14.0], survival: {probability: 0.5, time: 8.0}}
  - {name: r2, start: [8.0, 14.0], survival: {probability: 0.5, time: 8.0}}
  - {name: spare, start: [0.0, 18.0], survival: {probability: 0.9, time: 8.0}}
destinations:
  - {name: d1, position: [-10.0, 0.0], reward: 30.0}
  - {name: d2, position: [10.0, 0.0], reward: 30.0}
