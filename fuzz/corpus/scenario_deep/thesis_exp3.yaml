# Thesis experiment 3 (Park, Figure 9): as experiment 1 with checkpoints (3, 6); rates log(2)/6
# (r1) and log(10/3)/6 (r2), i.e. survival to tau_2 = 6 with probability 0.5 and 0.3.
name: thesis-experiment-3
checkpoints: [3.0, 6.0]
robots:
  - name: r1
    start: [0.0, 10.0]
    survival: {probability: 0.5, time: 6.0}
  - name: r2
    start: [10.0, 10.0]
    survival: {probability: 0.3, time: 6.0}
destinations:
  - name: d1
    position: [-10.0, 0.0]
    reward: 10.0
  - name: d2
    position: [10.0, 0.0]
    reward: 15.0
