# Cluttered indoor lab: a 12 x 20 x 3.2 m room (centred over the origin) with tables, shelves and
# ceiling lights.
kind: lab
size: [12, 20, 3.2]
tables: 8
shelves: 6
