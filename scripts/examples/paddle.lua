-- A turning paddle mixes a tank. The paddle is an oriented box on a vertical axis through its
-- centre; its motion returns a rotation (the solver differentiates it into the angular
-- velocity). A cylinder pier and a sphere stand in the flow. The stats show the force and
-- torque of the water on each of them (obstacle_*_f*, obstacle_*_t*).

local spacing = param("spacing", 0.025, { min = 0.005, max = 0.1, description = "particle spacing (m)" })
local rate = param("turn_rate", 3.0, { min = 0, max = 20, description = "paddle speed (rad/s)" })

local W, D, depth = 1.0, 1.0, 0.3

scene {
  name = "paddle",
  preset = "water",
  expected_speed = 1.5,
  domain = { min = { 0, 0, 0 }, max = { W, 0.7, D } },
  fluid = { block { min = { 0, 0, 0 }, max = { W, depth, D }, spacing = spacing } },
  obstacles = {
    oriented_box {
      name = "paddle", position = { W / 2, 0.2, D / 2 }, size = { 0.6, 0.3, 0.04 },
      motion = function(t)
        -- Spin up over the first second, then turn at a constant rate.
        local angle = t < 1 and 0.5 * rate * t * t or rate * (t - 0.5)
        return { rotation = { axis = { 0, 1, 0 }, angle = angle } }
      end,
    },
    cylinder { name = "pier", position = { 0.15, 0.25, 0.15 }, radius = 0.05, length = 0.5 },
    sphere { name = "ball", position = { 0.82, 0.12, 0.8 }, radius = 0.08 },
  },
  render = {
    camera = { eye = { 1.6, 1.3, 2.0 }, target = { W / 2, 0.1, D / 2 } },
    color_by = "speed",
    color_ranges = { speed = { 0, 1 } },
  },
  output = { fps = 60, frames = 600 },
}
