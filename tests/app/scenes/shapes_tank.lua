-- A small tank with shaped obstacles: a sphere under water and a turning mesh, for the program's tests.
scene {
  name = "shapes_tank",
  preset = "water",
  expected_speed = 1.0,
  domain = { min = {0, 0, 0}, max = {0.4, 0.4, 0.4} },
  fluid = { block { min = {0, 0, 0}, max = {0.4, 0.2, 0.4}, spacing = 0.025 } },
  obstacles = {
    sphere { name = "ball", position = {0.2, 0.1, 0.2}, radius = 0.06 },
    mesh { name = "star", file = "../../../assets/meshes/star.obj", position = {0.2, 0.3, 0.2}, scale = 0.2,
           motion = function(t) return { rotation = { axis = {0, 1, 0}, angle = 3 * t } } end },
  },
  render = { camera = { eye = {0.7, 0.6, 0.9}, target = {0.2, 0.15, 0.2}, fov = 45 },
             color_by = "speed", width = 320, height = 180 },
  output = { fps = 60, frames = 6 },
}
