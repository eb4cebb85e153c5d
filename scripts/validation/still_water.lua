-- Still water in the water preset: a block fills the floor of a closed 3D box and is released
-- from rest. The initial compression wave must die out (kinetic energy decays), nothing may
-- leave the box, and the density error must stay small.

local side = param("side", 0.2, { min = 0.01, max = 10, description = "box side, m" })
local resolution = param("resolution", 10, { min = 4, max = 100, description = "particles across the side" })

local g = 9.81
local spacing = side / resolution
local fill = side / 2
local vmax = 2 * math.sqrt(g * fill)

-- A block holds floor(size / spacing) particles per axis: the pad keeps rounding from
-- dropping a layer.
local pad = 1e-3 * spacing

scene {
  name = "still_water",
  preset = "water",
  spacing = spacing,
  expected_speed = vmax,
  params = { gravity = { 0, -g, 0 } },
  domain = { min = { 0, 0, 0 }, max = { side, side, side } },
  fluid = { block { min = { 0, 0, 0 }, max = { side + pad, fill + pad, side + pad }, spacing = spacing } },
  render = {
    camera = { eye = { 1.6 * side, side, 2.2 * side }, target = { side / 2, fill / 3, side / 2 } },
    color_by = "density",
    point_radius = spacing / 2,
  },
  output = { fps = 100, frames = 100 },
}
