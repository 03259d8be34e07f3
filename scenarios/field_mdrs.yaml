# A field trial in a geodetic frame: three rovers leave the Mars Desert Research Station
# (Hanksville, Utah) for four survey sites 1-2 km away. Positions are [latitude, longitude]
# in degrees (WGS84), projected onto the plane tangent at `frame.origin` (metres east and
# north); speeds are in m/s, checkpoint times in seconds, rewards in seconds of driving saved.
name: field-mdrs
frame: {type: geodetic, origin: [38.40640, -110.79190]}
time_cost: 1.0
checkpoints: [600.0, 1200.0, 1800.0]
robots:
  - {name: rover_a, start: [38.40640, -110.79190], speed: 1.2,
     survival: {probability: 0.85, time: 3600.0}}
  - {name: rover_b, start: [38.40610, -110.79110], speed: 1.0,
     survival: {probability: 0.8, time: 3600.0}}
  - {name: rover_c, start: [38.40690, -110.79260], speed: 0.8,
     survival: {probability: 0.9, time: 3600.0}}
destinations:
  - {name: north_ridge, position: [38.42010, -110.78950], reward: 4000.0}
  - {name: east_wash, position: [38.40420, -110.77020], reward: 5000.0}
  - {name: south_butte, position: [38.39180, -110.80080], reward: 4500.0}
  - {name: west_mesa, position: [38.40900, -110.81300], reward: 3000.0}
