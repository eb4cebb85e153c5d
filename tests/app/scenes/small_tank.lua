-- A small column released against a gate, fast enough for the program's tests.
local N = param("particles", 1500, { min = 1, max = 100000, description = "fluid particle count" })
scene {
  name = "small_tank",
  preset = "paper",
  params = { viscosity = 0.05 },
  domain = { min = {0, 0, 0}, max = {2.4, 1.5, 0.6} },
  fluid = { block { min = {0, 0, 0}, max = {0.6, 0.8, 0.6}, count = N } },
  obstacles = {
    box { name = "gate", min = {0.62, 0, 0}, max = {0.72, 1.0, 0.6},
          motion = function(t) return {0, math.max(0, t - 0.02) * 4.0, 0} end },
  },
  render = { camera = { eye = {1.2, 1.0, 3.5}, target = {1.2, 0.4, 0.3}, fov = 45 },
             color_by = "speed", width = 320, height = 180 },
  output = { fps = 120, frames = 12 },
}
