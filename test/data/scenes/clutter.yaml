# Test scene (issue 9): the warehouse's 1 m x 1 m pillar at the map origin among crates, cartons,
# barrels and a brick wall behind it.
name: clutter
lighting: {ambient: 0.6, directional: 0.4, direction_to_light: [0.3, 0.2, 1.0]}
origins:
  cylinder: {x: 0.0, y: 0.0, yaw_deg: 0.0}
textures:
  floor: {type: concrete, mean: 0.45, contrast: 0.2, tile_m: 2.0, seed: 1}
  concrete: {type: concrete, mean: 0.55, contrast: 0.22, tile_m: 1.5, seed: 2}
  steel: {type: painted_metal, mean: 0.45, contrast: 0.15, tile_m: 1.0, seed: 3}
  brick: {type: brick, mean: 0.42, contrast: 0.25, tile_m: 0.6, seed: 5}
  crate: {type: wood, mean: 0.55, contrast: 0.3, tile_m: 1.0, seed: 17}
  cardboard: {type: flat, mean: 0.55, contrast: 0.08, tile_m: 0.5, seed: 19}
  barrel: {type: painted_metal, mean: 0.28, contrast: 0.1, tile_m: 0.5, seed: 22}
objects:
  # A 26 m x 16 m hall, 10 m high, from x = -13 to 13 and y = -8 to 8 (the MAV starts at (-7, 0)
  # facing +x, the end wall 16 m ahead): a background within the matcher's range, as in the
  # warehouse.
  - {name: floor, type: box, center: [0.0, 0.0, -0.1], size: [26.0, 16.0, 0.2], texture: floor}
  - {name: roof, type: box, center: [0.0, 0.0, 10.15], size: [26.0, 16.0, 0.3], texture: steel}
  - {name: wall_east, type: box, center: [9.15, 0.0, 5.0], size: [0.3, 16.0, 10.0], texture: brick}
  - {name: wall_west, type: box, center: [-13.15, 0.0, 5.0], size: [0.3, 16.0, 10.0], texture: brick}
  - {name: wall_north, type: box, center: [-2.0, 8.15, 5.0], size: [22.6, 0.3, 10.0], texture: brick}
  - {name: wall_south, type: box, center: [-2.0, -8.15, 5.0], size: [22.6, 0.3, 10.0], texture: brick}
  - {name: pillar, type: box, center: [0.0, 0.0, 3.75], size: [1.0, 1.0, 7.5], texture: concrete}
  - {name: crate, type: box, center: [-3.0, -1.5, 0.5], size: [1.2, 1.0, 1.0], yaw_deg: 15.0, texture: crate}
  - {name: crate_stack, type: box, center: [-2.0, 2.0, 0.8], size: [1.0, 1.0, 1.6], texture: crate}
  - {name: cartons, type: box, center: [1.5, -1.8, 0.4], size: [0.8, 1.2, 0.8], texture: cardboard}
  - {name: barrels, type: cylinder, base: [-4.5, 1.2, 0.0], radius: 0.3, height: 0.9, segments: 16, texture: barrel, repeat: {count: 3, step: [0.0, 0.65, 0.0]}}
  - {name: back_wall, type: box, center: [5.0, 0.0, 2.5], size: [0.3, 12.0, 5.0], texture: brick}
