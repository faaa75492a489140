# The University of Bologna prototype of Id√†, Briot, Carricato (IEEE Access 2021), Tabh cables 1-3 only.
# Pulley frames: z is the swivel axis (the incoming cable runs along +z at D), as in Table 1.
# The tables are rounded (the calibrated pulley radii are 22.5 mm); they are kept as printed.
# Winch entries are the controller's drive settings, not from the paper: set them for your drives.
name: unibo-3cable
gravity: [0, 0, -9.81]
angles: xyz
platform:
  mass: 8.0
  inertia_com: [[0.1338, 0.0059, 0.0021], [0.0059, 0.1814, -0.0055], [0.0021, -0.0055, 0.2602]]
  com: [0.002, -0.002, 0.200]
cables:
  - name: "1"
    pulley: {d: [0.219, -1.316, 0.527], radius: 0.025, x: [0, 1, 0], y: [0, 0, -1], z: [-1, 0, 0]}
    attachment: [-0.144, -90.21, 0.264]
    winch: {node_id: 1, drum_radius: 0.02, gear_ratio: 1.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: "2"
    pulley: {d: [2.295, -1.158, 0.521], radius: 0.025, x: [-1, 0, 0], y: [0, 0, -1], z: [0, -1, 0]}
    attachment: [0.115, -0.233, 0.270]
    winch: {node_id: 2, drum_radius: 0.02, gear_ratio: 1.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
  - name: ±3"
    pulley: {d: [2.153, 0.973, 0.560], radius: 0.025, x: [0, -1, 0], y: [0, 0, -1], z: [1, 0, 0]}
    attachment: [0.142, 0.220, 0.266]
    winch: {node_id: 3, drum_radius: 0.02, gear_ratio: 1.0, counts_per_rev: 4096, sign: 1, length_offset: 0.0}
