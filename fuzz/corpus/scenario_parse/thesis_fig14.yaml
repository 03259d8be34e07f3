# Thesis Figure 14 (Park): experiment 3 with checkpoints (2, 3, 4.8, 6); r1's path curves
# toward d1.
name: thesis-figure-14
checkpoints: [2.0, 3.0, 4.8, 6.0]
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
