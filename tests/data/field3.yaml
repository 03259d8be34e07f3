name: field-trial-3x3
time_cost: 0.5
checkpoints: [4.0, 8.0, 12.0]
robots:
  - {name: rover_a, start: [0.0, 0.0], survival: {probability: 0.8, time: 12.0}, speed: 1.5}
  - {name: rover_b, start: [5.0, 0.0], failure_rate: 0.05}
  - {name: rover_c, start: [10.0, 0.0], survival: {probability: 0.6, time: 12.0}, speed: 0.8}
destinations:
  - {name: ridge, position: [-8.0, 12.0], reward: 12.0}
  - {name: crater, position: [6.0, 15.0], reward: 20.0}
  - {name: delta, position: [18.0, 10.0], reward: 9.0}
