# Thesis experiment 2 (Park, Figure 7): both robots start at (7, 10); rates log(10)/5 (r1) and
# log(5)/5 (r2), i.e. survival to tau_1 = 5 with probability 0.1 and 0.2.
name: thesis-experiment-2
checkpoints: [5.0]
robots:
  - name: r1
    start: [7.0, 10.0]
    survival: {probability: 0.1, time: 5.0}
  - name: r2
    start: [7.0, 10.0]
    survival: {probability: 0.2, time: 5.0}
destinations:
  - name: d1
    position: [-10.0, 0.0]
    reward: 10.0
  - name: d2
    position: [10.0, 0.0]
    reward: 15.0
