# Short distances and several checkpoints: robots can finish before the last checkpoint, and a
# finished task counts only if its robot survives to report it at the next checkpoint.
name: early-finish
checkpoints: [2.0, 4.0, 6.0, 8.0]
robots:
  - {name: r1, start: [0.0, 0.0], survival: {probability: 0.7, time: 8.0}}
  - {name: r2, start: [6.0, 0.0], survival: {probability: 0.5, time: 8.0}}
destinations:
  - {name: near, position: [3.0, 2.0], reward: 10.0}
  - {name: far, position: [12.0, 5.0], reward: 16.0}
