# The ONERA-like warehouse of the paper's Section IV (a disused industrial hall, 60 m x 40 m,
# 10 m high), in its own frame W: x east, y north, z up, floor at z = 0. The three missions'
# surfaces are all defined around the map origin; `origins` places the map frame of each
# mission at its structure, so one building serves the three flights:
#   cylinder: the square concrete pillar (1 m x 1 m x 7.5 m) at W(-16, -8), 6 m of free space
#             around it (the virtual cylinder is 4.5 m from its axis);
#   plane:    the mezzanine over a storage area, front edge at W y = 10, the virtual plane at
#             W y = 6 (4 m in front), x in [2.5, 21.5], z in [1, 6];
#   tunnel:   a train-wagon-like box (16 m long, 4.5 m wide with a 5.3 m skirt, roof at 2.9 m)
#             on rails at W(12, -10), 0.5-1 m inside the tunnel's trapezoid (bottom 8 m,
#             top 5 m, from 0.5 m to 3.5 m high).
# Format and every key: doc/scenes.md.
name: onera_warehouse

lighting: {ambient: 0.6, directional: 0.4, direction_to_light: [0.3, 0.2, 1.0]}

origins:
  cylinder: {x: -16.0, y: -8.0, yaw_deg: 0.0}
  plane: {x: 12.0, y: 6.0, yaw_deg: 0.0}
  tunnel: {x: 12.0, y: -10.0, yaw_deg: 0.0}

textures:
  floor: {type: floor, mean: 0.45, contrast: 0.12, tile_m: 4.0, seed: 1}
  pillar_concrete: {type: concrete, mean: 0.55, contrast: 0.22, tile_m: 1.5, seed: 2}
  column_concrete: {type: concrete, mean: 0.5, contrast: 0.18, tile_m: 2.0, seed: 3}
  slab_concrete: {type: concrete, mean: 0.5, contrast: 0.2, tile_m: 2.0, seed: 4}
  brick_wall: {type: brick, mean: 0.42, contrast: 0.25, tile_m: 0.6, seed: 5}
  cladding: {type: corrugated, mean: 0.6, contrast: 0.15, tile_m: 1.2, seed: 6}
  white_paint: {type: flat, mean: 0.8, contrast: 0.02, tile_m: 1.0, seed: 7}
  roof_steel: {type: painted_metal, mean: 0.3, contrast: 0.1, tile_m: 4.0, seed: 8}
  steel_blue: {type: painted_metal, mean: 0.32, contrast: 0.08, tile_m: 2.0, seed: 9}
  steel_orange: {type: painted_metal, mean: 0.62, contrast: 0.08, tile_m: 1.0, seed: 10}
  wagon_body: {type: painted_metal, mean: 0.42, contrast: 0.05, tile_m: 3.0, seed: 11}
  wagon_door: {type: painted_metal, mean: 0.55, contrast: 0.06, tile_m: 1.5, seed: 12}
  wagon_roof: {type: corrugated, mean: 0.5, contrast: 0.12, tile_m: 0.8, seed: 13}
  dark_metal: {type: painted_metal, mean: 0.15, contrast: 0.15, tile_m: 1.0, seed: 14}
  rail_steel: {type: painted_metal, mean: 0.35, contrast: 0.2, tile_m: 0.5, seed: 15}
  sleeper: {type: concrete, mean: 0.5, contrast: 0.25, tile_m: 0.8, seed: 16}
  crate_wood: {type: wood, mean: 0.55, contrast: 0.3, tile_m: 1.0, seed: 17}
  pallet_wood: {type: wood, mean: 0.5, contrast: 0.35, tile_m: 0.6, seed: 18}
  cardboard: {type: flat, mean: 0.55, contrast: 0.08, tile_m: 0.5, seed: 19}
  hazard: {type: hazard, mean: 0.5, contrast: 0.7, tile_m: 0.8, seed: 20}
  marking: {type: flat, mean: 0.85, contrast: 0.03, tile_m: 1.0, seed: 21}
  barrel_blue: {type: painted_metal, mean: 0.28, contrast: 0.1, tile_m: 0.5, seed: 22}
  window: {type: flat, mean: 0.95, contrast: 0.02, tile_m: 1.0, seed: 23}

objects:
  # --- the building -----------------------------------------------------------------------
  - {name: floor, type: box, center: [0.0, 0.0, -0.1], size: [60.6, 40.6, 0.2], texture: floor}
  - {name: roof, type: box, center: [0.0, 0.0, 10.15], size: [60.6, 40.6, 0.3], texture: roof_steel}
  - {name: wall_south_brick, type: box, center: [0.0, -20.15, 1.5], size: [60.6, 0.3, 3.0], texture: brick_wall}
  - {name: wall_south_cladding, type: box, center: [0.0, -20.15, 6.5], size: [60.6, 0.3, 7.0], texture: cladding}
  - {name: wall_north_brick, type: box, center: [0.0, 20.15, 1.5], size: [60.6, 0.3, 3.0], texture: brick_wall}
  - {name: wall_north_cladding, type: box, center: [0.0, 20.15, 6.5], size: [60.6, 0.3, 7.0], texture: cladding}
  - {name: wall_west_brick, type: box, center: [-30.15, 0.0, 1.5], size: [0.3, 40.0, 3.0], texture: brick_wall}
  - {name: wall_west_cladding, type: box, center: [-30.15, 0.0, 6.5], size: [0.3, 40.0, 7.0], texture: cladding}
  - {name: wall_east_brick, type: box, center: [30.15, 0.0, 1.5], size: [0.3, 40.0, 3.0], texture: brick_wall}
  - {name: wall_east_cladding, type: box, center: [30.15, 0.0, 6.5], size: [0.3, 40.0, 7.0], texture: cladding}
  # A freshly painted stretch of wall behind the mezzanine: a textureless area.
  - {name: painted_wall, type: rectangle, center: [16.0, 19.98, 6.0], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [10.0, 4.0], texture: white_paint}
  - {name: roof_truss, type: box, center: [-24.0, 0.0, 9.6], size: [0.3, 40.0, 0.8], texture: steel_blue, repeat: {count: 5, step: [12.0, 0.0, 0.0]}}
  - {name: window_west, type: rectangle, center: [-29.98, -15.0, 8.0], axis_u: [0, 1, 0], axis_v: [0, 0, 1], size: [4.0, 1.5], texture: window, repeat: {count: 4, step: [0.0, 10.0, 0.0]}}
  - {name: window_east, type: rectangle, center: [29.98, -15.0, 8.0], axis_u: [0, 1, 0], axis_v: [0, 0, 1], size: [4.0, 1.5], texture: window, repeat: {count: 4, step: [0.0, 10.0, 0.0]}}
  - {name: door_south, type: rectangle, center: [-8.0, -19.98, 2.2], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [5.0, 4.4], texture: steel_orange}

  # --- cylinder mission: the pillar and the hall's other columns ----------------------------
  - {name: pillar, type: box, center: [-16.0, -8.0, 3.75], size: [1.0, 1.0, 7.5], texture: pillar_concrete}
  - {name: pillar_guard, type: box, center: [-16.0, -8.0, 0.6], size: [1.04, 1.04, 1.2], texture: hazard}
  - {name: column_sw, type: box, center: [-4.0, -8.0, 4.6], size: [0.6, 0.6, 9.2], texture: column_concrete}
  - {name: column_nw, type: box, center: [-16.0, 8.0, 4.6], size: [0.6, 0.6, 9.2], texture: column_concrete}
  - {name: column_n, type: box, center: [-4.0, 8.0, 4.6], size: [0.6, 0.6, 9.2], texture: column_concrete}
  # Floor markings: the keep-out square around the pillar and the main aisle's lines.
  - {name: keep_out_s, type: rectangle, center: [-16.0, -10.0, 0.003], axis_u: [1, 0, 0], axis_v: [0, 1, 0], size: [4.1, 0.1], texture: marking}
  - {name: keep_out_n, type: rectangle, center: [-16.0, -6.0, 0.003], axis_u: [1, 0, 0], axis_v: [0, 1, 0], size: [4.1, 0.1], texture: marking}
  - {name: keep_out_w, type: rectangle, center: [-18.0, -8.0, 0.003], axis_u: [1, 0, 0], axis_v: [0, 1, 0], size: [0.1, 4.1], texture: marking}
  - {name: keep_out_e, type: rectangle, center: [-14.0, -8.0, 0.003], axis_u: [1, 0, 0], axis_v: [0, 1, 0], size: [0.1, 4.1], texture: marking}
  - {name: aisle_line, type: rectangle, center: [0.0, -1.5, 0.003], axis_u: [1, 0, 0], axis_v: [0, 1, 0], size: [58.0, 0.12], texture: marking, repeat: {count: 2, step: [0.0, 3.0, 0.0]}}
  - {name: aisle_dash, type: rectangle, center: [-28.0, 0.0, 0.003], axis_u: [1, 0, 0], axis_v: [0, 1, 0], size: [1.0, 0.1], texture: marking, repeat: {count: 29, step: [2.0, 0.0, 0.0]}}

  # --- plane mission: the mezzanine and the storage area under it --------------------------
  - {name: mezzanine_deck, type: box, center: [12.0, 14.75, 3.3], size: [22.0, 9.5, 0.3], texture: slab_concrete}
  - {name: mezzanine_edge_beam, type: box, center: [12.0, 10.1, 2.95], size: [22.0, 0.2, 0.4], texture: steel_blue}
  - {name: mezzanine_edge_stripes, type: rectangle, center: [12.0, 9.99, 3.3], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [22.0, 0.3], texture: hazard}
  - {name: mezzanine_column_front, type: box, center: [1.5, 10.2, 1.4], size: [0.25, 0.25, 2.8], texture: steel_blue, repeat: {count: 6, step: [4.2, 0.0, 0.0]}}
  - {name: mezzanine_column_back, type: box, center: [1.5, 19.3, 1.4], size: [0.25, 0.25, 2.8], texture: steel_blue, repeat: {count: 6, step: [4.2, 0.0, 0.0]}}
  - {name: railing_post, type: box, center: [1.25, 10.1, 4.0], size: [0.05, 0.05, 1.1], texture: steel_orange, repeat: {count: 15, step: [1.535, 0.0, 0.0]}}
  - {name: railing_top, type: box, center: [12.0, 10.1, 4.55], size: [22.0, 0.06, 0.06], texture: steel_orange}
  - {name: railing_mid, type: box, center: [12.0, 10.1, 4.0], size: [22.0, 0.04, 0.04], texture: steel_orange}
  - {name: stairs, type: box, center: [24.0, 12.3, 1.7], size: [1.2, 5.2, 0.15], rpy_deg: [40.0, 0.0, 0.0], texture: steel_orange}
  # Racks under the deck: uprights, three shelves, goods.
  - {name: rack_upright_front, type: box, center: [1.3, 11.0, 1.4], size: [0.08, 0.08, 2.8], texture: steel_orange, repeat: {count: 8, step: [3.0, 0.0, 0.0]}}
  - {name: rack_upright_back, type: box, center: [1.3, 12.1, 1.4], size: [0.08, 0.08, 2.8], texture: steel_orange, repeat: {count: 8, step: [3.0, 0.0, 0.0]}}
  - {name: rack_shelf, type: box, center: [11.8, 11.55, 0.15], size: [21.1, 1.2, 0.06], texture: steel_blue, repeat: {count: 3, step: [0.0, 0.0, 0.95]}}
  - {name: rack_beam, type: box, center: [11.8, 10.95, 0.2], size: [21.1, 0.06, 0.12], texture: steel_orange, repeat: {count: 3, step: [0.0, 0.0, 0.95]}}
  - {name: goods_crates_low, type: box, center: [1.9, 11.55, 0.5], size: [0.9, 1.0, 0.64], texture: crate_wood, repeat: {count: 10, step: [1.05, 0.0, 0.0]}}
  - {name: goods_cartons_low, type: box, center: [13.0, 11.6, 0.45], size: [0.6, 0.9, 0.55], texture: cardboard, repeat: {count: 12, step: [0.8, 0.0, 0.0]}}
  - {name: goods_cartons_mid, type: box, center: [2.0, 11.6, 1.42], size: [0.7, 0.9, 0.6], texture: cardboard, repeat: {count: 7, step: [0.95, 0.0, 0.0]}}
  - {name: goods_pallets_mid, type: box, center: [11.5, 11.55, 1.3], size: [1.2, 1.0, 0.35], texture: pallet_wood, repeat: {count: 5, step: [1.6, 0.0, 0.0]}}
  - {name: goods_barrels_mid, type: cylinder, base: [19.5, 11.5, 1.18], radius: 0.3, height: 0.85, segments: 16, texture: barrel_blue, repeat: {count: 3, step: [0.7, 0.0, 0.0]}}
  - {name: goods_crates_high, type: box, center: [3.5, 11.55, 2.35], size: [1.1, 1.0, 0.5], texture: crate_wood, repeat: {count: 6, step: [3.0, 0.0, 0.0]}}
  - {name: back_rack, type: box, center: [12.0, 17.0, 1.2], size: [20.0, 1.5, 2.4], texture: cardboard}
  - {name: back_rack_frame, type: box, center: [2.0, 16.2, 1.3], size: [0.1, 0.1, 2.6], texture: steel_orange, repeat: {count: 11, step: [2.0, 0.0, 0.0]}}
  # Goods stored on the deck.
  - {name: deck_crate_stack, type: box, center: [3.5, 12.5, 3.95], size: [1.2, 1.0, 1.0], texture: crate_wood, repeat: {count: 4, step: [5.0, 0.0, 0.0]}}
  - {name: deck_crate_top, type: box, center: [3.6, 12.6, 4.75], size: [1.0, 0.8, 0.6], texture: crate_wood, repeat: {count: 2, step: [10.0, 0.0, 0.0]}}
  - {name: deck_cartons, type: box, center: [6.5, 13.5, 3.85], size: [2.0, 1.2, 0.8], texture: cardboard, repeat: {count: 3, step: [5.0, 0.0, 0.0]}}
  - {name: deck_barrels, type: cylinder, base: [20.5, 12.0, 3.45], radius: 0.3, height: 0.9, segments: 16, texture: barrel_blue, repeat: {count: 2, step: [0.0, 0.7, 0.0]}}
  - {name: deck_pallet_pile, type: box, center: [16.0, 16.0, 3.9], size: [1.2, 1.0, 0.9], texture: pallet_wood}

  # --- tunnel mission: the wagon on its track ----------------------------------------------
  # The body's lower part (skirt) is wider, following the tunnel's slanted sides.
  - {name: wagon_body, type: box, center: [12.0, -10.0, 2.1], size: [16.0, 4.5, 1.4], texture: wagon_body}
  - {name: wagon_skirt, type: box, center: [12.0, -10.0, 1.3], size: [16.0, 5.3, 0.6], texture: wagon_body}
  - {name: wagon_roof, type: box, center: [12.0, -10.0, 2.85], size: [16.0, 4.3, 0.1], texture: wagon_roof}
  - {name: wagon_underframe, type: box, center: [12.0, -10.0, 0.95], size: [15.5, 3.6, 0.1], texture: dark_metal}
  - {name: wagon_bogie, type: box, center: [6.8, -10.0, 0.65], size: [2.6, 2.4, 0.5], texture: dark_metal, repeat: {count: 2, step: [10.4, 0.0, 0.0]}}
  - {name: wagon_door_right, type: rectangle, center: [12.0, -7.74, 2.2], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [3.0, 1.1], texture: wagon_door}
  - {name: wagon_door_left, type: rectangle, center: [12.0, -12.26, 2.2], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [3.0, 1.1], texture: wagon_door}
  - {name: wagon_vent_right, type: rectangle, center: [6.0, -7.74, 2.45], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [0.8, 0.3], texture: dark_metal, repeat: {count: 4, step: [4.0, 0.0, 0.0]}}
  - {name: wagon_vent_left, type: rectangle, center: [6.0, -12.26, 2.45], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [0.8, 0.3], texture: dark_metal, repeat: {count: 4, step: [4.0, 0.0, 0.0]}}
  - {name: wagon_stripe_right, type: rectangle, center: [12.0, -7.345, 1.3], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [15.8, 0.12], texture: marking}
  - {name: wagon_stripe_left, type: rectangle, center: [12.0, -12.655, 1.3], axis_u: [1, 0, 0], axis_v: [0, 0, 1], size: [15.8, 0.12], texture: marking}
  - {name: wagon_hatch, type: box, center: [8.0, -10.0, 2.93], size: [1.0, 1.0, 0.06], texture: dark_metal, repeat: {count: 3, step: [4.0, 0.0, 0.0]}}
  - {name: wagon_buffer, type: box, center: [3.9, -11.0, 1.3], size: [0.2, 0.35, 0.35], texture: rail_steel, repeat: {count: 2, step: [0.0, 2.0, 0.0]}}
  - {name: wagon_buffer_east, type: box, center: [20.1, -11.0, 1.3], size: [0.2, 0.35, 0.35], texture: rail_steel, repeat: {count: 2, step: [0.0, 2.0, 0.0]}}
  - {name: rail, type: box, center: [15.0, -10.72, 0.075], size: [29.6, 0.07, 0.15], texture: rail_steel, repeat: {count: 2, step: [0.0, 1.44, 0.0]}}
  - {name: sleeper, type: box, center: [1.0, -10.0, 0.05], size: [0.25, 2.4, 0.1], texture: sleeper, repeat: {count: 48, step: [0.6, 0.0, 0.0]}}

  # --- clutter ----------------------------------------------------------------------------
  - {name: west_rack_shelf, type: box, center: [-28.9, 0.0, 0.3], size: [1.1, 34.0, 0.06], texture: steel_blue, repeat: {count: 4, step: [0.0, 0.0, 1.4]}}
  - {name: west_rack_upright, type: box, center: [-28.4, -17.0, 2.6], size: [0.1, 0.1, 5.2], texture: steel_orange, repeat: {count: 13, step: [0.0, 2.833, 0.0]}}
  - {name: west_rack_goods_0, type: box, center: [-28.9, -15.5, 0.75], size: [1.0, 2.4, 0.8], texture: cardboard, repeat: {count: 9, step: [0.0, 3.5, 0.0]}}
  - {name: west_rack_goods_1, type: box, center: [-28.9, -16.2, 2.1], size: [1.0, 1.6, 0.9], texture: crate_wood, repeat: {count: 10, step: [0.0, 3.3, 0.0]}}
  - {name: west_rack_goods_2, type: box, center: [-28.9, -14.0, 3.45], size: [1.0, 2.0, 0.7], texture: pallet_wood, repeat: {count: 6, step: [0.0, 5.0, 0.0]}}
  - {name: crate_pile, type: box, center: [-6.5, -1.0, 0.5], size: [1.2, 1.0, 1.0], texture: crate_wood, repeat: {count: 4, step: [1.3, 0.2, 0.0]}}
  - {name: crate_pile_top, type: box, center: [-5.9, -0.9, 1.4], size: [1.1, 0.9, 0.8], texture: crate_wood, repeat: {count: 2, step: [1.6, 0.3, 0.0]}}
  - {name: pallet_stack, type: box, center: [-10.0, 2.5, 0.6], size: [1.2, 1.0, 1.2], texture: pallet_wood, repeat: {count: 3, step: [1.5, 0.0, 0.0]}}
  - {name: skewed_crate, type: box, center: [-1.5, 1.5, 0.4], size: [1.4, 0.9, 0.8], yaw_deg: 25.0, texture: crate_wood}
  - {name: barrels, type: cylinder, base: [-25.0, 14.0, 0.0], radius: 0.3, height: 0.9, segments: 16, texture: barrel_blue, repeat: {count: 4, step: [0.65, 0.0, 0.0]}}
  - {name: barrels_row2, type: cylinder, base: [-25.0, 14.7, 0.0], radius: 0.3, height: 0.9, segments: 16, texture: barrel_blue, repeat: {count: 3, step: [0.65, 0.0, 0.0]}}
  - {name: tank, type: cylinder, base: [-24.0, -15.5, 0.0], radius: 1.2, height: 3.5, segments: 24, texture: rail_steel}
  - {name: forklift_body, type: box, center: [-8.0, 14.0, 0.8], size: [2.2, 1.2, 1.4], yaw_deg: 90.0, texture: steel_orange}
  - {name: forklift_mast, type: box, center: [-8.0, 12.8, 1.6], size: [1.0, 0.15, 3.0], texture: dark_metal}
  - {name: forklift_fork, type: box, center: [-8.0, 12.2, 0.1], size: [0.9, 1.1, 0.05], texture: dark_metal}
  - {name: container, type: box, center: [26.0, -15.0, 1.3], size: [2.4, 6.0, 2.6], texture: cladding}
  - {name: workbench, type: box, center: [26.5, 2.0, 0.45], size: [1.0, 3.0, 0.9], texture: crate_wood}
  - {name: cabinet, type: box, center: [29.5, 6.0, 1.0], size: [0.6, 2.0, 2.0], texture: steel_blue}
