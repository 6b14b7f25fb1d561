# Open field at dusk: physical sky with a low, warm sun (time of day in hours; 18.5 and later is night).
# A recipe uses it with `scene: ../scenes/field_dusk.yaml`; keys: README.md, "Scenes".
kind: field
time_of_day: 17.5
ground_size: 300
