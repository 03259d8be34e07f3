# Three robots, three destinations, two checkpoints: the n-robot tree (5 decision nodes).
# The middle robot is the most likely to fail; the outer two hedge toward the middle reef.
name: three-robots
checkpoints: [3.0, 6.0]
robots:
  - {name: r1, start: [-12.0, 12.0], survival: {probability: 0.7, time: 6.0}}
  - {name: r2, start: [0.0, 14.0], survival: {probability: 0.4, time: 6.0}}
  - {name: r3, start: [12.0, 12.0], survival: {probability: 0.8, time: 6.0}}
destinations:
  - {name: west, position: [-12.0, 0.0], reward: 10.0}
  - {name: centre, position: [0.0, 0.0], reward: 20.0}
  - {name: east, position: [12.0, 0.0], reward: 12.0}
