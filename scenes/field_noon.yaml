# Open field at midday: high sun in the south, bright physical sky.
kind: field
time_of_day: 12
ground_size: 300
