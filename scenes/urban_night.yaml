# Urban street at night: moonlight, dark sky, street lamps on; seeded buildings along a 120 m street.
kind: urban
time_of_day: 21
street_length: 120
road_width: 8
building_height: [10, 35]
