# The Panda at a table: a part to move from the left of a wall to its right (examples/pick_and_place.py).
# Load it with manip.collision.load_scene(robot, path) or `manip plan panda --scene <this file>`.
units: {length: m, angle: deg}     # m and rad by default (mm and deg accepted)
resolution: 0.02                   # the joint-space step of path checks [rad or m], <= 0.1
margin: 0.0                        # security margin [m]: closer counts as a collision
obstacles:
  - {name: floor, plane: [0, 0, 1], offset: 0.0}                  # the half-space below z = 0
  - {name: table, box: [0.8, 1.2, 0.04], xyz: [0.5, 0, 0.18]}     # top at z = 0.2 m
  - {name: wall, box: [0.3, 0.04, 0.3], xyz: [0.5, 0, 0.35]}      # [x, y, z] full sizes
  - {name: post, cylinder: [0.03, 0.4], xyz: [0.2, -0.45, 0.4]}   # [radius, length], along z
  - {name: bar, capsule: [0.02, 0.3], xyz: [0.75, 0, 0.6], rpy: [90, 0, 0]}
  - {name: lamp, sphere: 0.05, xyz: [0.3, 0.45, 0.75]}
  - {name: stop, mesh: wedge.stl, scale: 0.001, xyz: [0.6, 0.25, 0.2]}  # STL/OBJ/DAE inside this folder
attached:                          # held by a link; xyz, rpy: the object's pose in that link's frame
  - {name: part, link: panda_hand, box: [0.03, 0.03, 0.12], xyz: [0, 0, 0.1], touch_links: [panda_leftfinger, panda_rightfinger]}
allow:                             # pairs never checked: links, geometries, obstacles, attached objects
  - [post, panda_link0]
disallow:                          # pairs always checked, whatever the automatic rules (wins over allow)
  - [panda_link4, panda_link6]
