# cylinder_detector parameters (private namespace); every one is described in
# doc/cylinder_detector.md. The defaults fly the paper's cylinder around the warehouse pillar.
mode: cylinder                 # cylinder: the faced pillar | plane: the facade ahead
frames_to_accumulate: 4        # stereo_depth's clouds per detection (5 Hz: 0.8 s)
cylinder_standoff_m: 3.79      # 0.707 m (the 1 m x 1 m pillar's circumscribed radius) + 3.79 = 4.5 m
cylinder_height_m: 7.0
cylinder_bottom_offset_m: 1.0
plane_standoff_m: 4.0
detect_in_flight: false        # the paper's detection runs before take-off
anchor_parallel_to_plan: false # anchored facade: face along the planned plane (onboard.launch detector_anchor: true)
plan_max_angle_deg: 5.0        # ... unless the facade is seen farther off it than this
detector:
  max_range_m: 12.0
  floor_prior_z_m: 0.0         # the take-off floor is z = 0 of map
  min_pillar_height_m: 2.0
  max_pillar_width_m: 2.5
  max_bearing_deg: 45.0
  depth_noise_at_1m_m: 0.0018  # measured on the simulated camera: 7 cm RMS at 6.4 m
  silhouette_edge_band_rad: 0.022  # 6 px at 268.5 px: the matcher's edge columns do not place a square
  min_inlier_share: 0.7
# In flight, after Accept: the accepted structure tracked in every cloud, its position fixes
# for state_estimator (doc/cylinder_detector.md, "Tracking").
track_accepted_structure: true
base_frame: base_link
position_fix_topic: /structure/position_fix
reference_facade_on_detection: true  # track a facade where the tracker places it in its detection cloud
reference_facade_views: 15           # ... at the median of its views' offsets of the fit from the front layer
reference_facade_spacing_m: 1.0      # ... each view's camera this far from the others'
own_front_limit_m: 0.04              # ... and each fix on its own view's front layer, within this of the median
tracker:
  gate_m: 0.3                  # points farther from the structure are something else
  max_range_m: 8.0
  max_points: 4000
  min_points: 150
  point_sigma_m: 0.03
  independent_points: 50       # correlated stereo errors: at most this many points count
  min_std_m: 0.01
  facade_min_std_m: 0.03       # a facade's fix: 2.8 cm RMS measured on the mezzanine's front
  max_correction_m: 0.25
  max_rms_m: 0.06
  facade_max_incidence_deg: 35.0   # a facade's points seen more obliquely (from above) are left out
  facade_heading_std_deg: 0.5      # the heading error a facade's fix allows for (its lateral lever)
  facade_layer_band_m: 0.075       # a facade's front layer in each view (2.5 sigma of a point's noise)
  facade_front_layer_share: 0.3
