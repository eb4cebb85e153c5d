-- Still water: a block of fluid settles in a closed box. A check of the boundaries and of
-- the equation of state: the fluid should come to rest with density rising with depth.

local N = param("particles", 8000, { min = 100, max = 2000000, description = "fluid particle count" })

-- Paper constants (h = 0.2): particles about h/2 apart; the block's footprint is fixed and
-- its height follows from N.
local spacing = 0.1
local side = 2.0
local fill = N * spacing ^ 3 / (side * side)

scene {
  name = "still_water",
  preset = "paper",
  domain = { min = { 0, 0, 0 }, max = { side, 1.5 * fill + 0.5, side } },
  fluid = { block { min = { 0, 0, 0 }, max = { side, fill, side }, count = N } },
  render = {
    camera = { eye = { 1.6 * side, fill + side, 2.2 * side }, target = { side / 2, fill / 3, side / 2 } },
    color_by = "density",
    point_radius = spacing / 2,
  },
  output = { fps = 60, frames = 240 },
}
