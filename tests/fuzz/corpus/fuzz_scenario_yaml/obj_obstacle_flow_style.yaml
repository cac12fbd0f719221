{name: flow, rope_length: 1.2, uav_radius: 0.08, bounds: {min: [-2, -2, 0], max: [2, 2, 3]},
 distance: [0.3, 1.1], theta_deg: [-60, 60],
 obstacles: [{mesh: ../../tests/fuzz/corpus/fuzz_mesh/cube.obj, position: [0, 0, 0], rpy_deg: [0, 0, 45], scale: [1, 2, 0.5]},
             {mesh: ../../tests/fuzz/corpus/fuzz_mesh/cube_ascii.stl, scale: -1}],
 start: [-1.5, -1.5, 2, 0, 0.7, 0], goal: [1.5, 1.5, 2, 90, 0.7, 10],
 planner: {algorithm: prm, time_limit_s: 1, seed: 7, simplify: false, motion_resolution_m: 0.02, simplify_time_s: 0},
 limits: {v_max: 1, a_max: 2}, body: {horizontal_offset: 0.05, thickness: 0.1, vertical_margin: 0.03, directions: 16}}
