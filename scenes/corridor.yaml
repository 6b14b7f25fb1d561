# Indoor corridor along +y: floor with a painted centre line, walls with doors every 4 m, ceiling lights.
# Recipes in this scene also get per-frame camera pose labels (training/corridor/<seq>.csv).
kind: corridor
width: 2.4
height: 2.7
length: 40
door_spacing: 4
