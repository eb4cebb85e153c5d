-- Free fall: a blob of water with no boundary to touch. Internal forces cancel pairwise, so the
-- centre of mass must follow y0 - g t^2 / 2.

local size = param("size", 0.1, { min = 0.01, max = 10, description = "blob edge, m" })
local resolution = param("resolution", 8, { min = 2, max = 100, description = "particles across the blob" })

local g = 9.81
local spacing = size / resolution
-- A block holds floor(size / spacing) particles per axis: the pad keeps rounding from
-- dropping a layer.
local pad = 1e-3 * spacing

scene {
  name = "free_fall",
  preset = "water",
  spacing = spacing,
  expected_speed = 1.0,
  params = { gravity = { 0, -g, 0 } },
  fluid = { block { min = { 0, 0, 0 }, max = { size + pad, size + pad, size + pad }, spacing = spacing } },
  render = {
    camera = { eye = { 0, -1, 4 }, target = { 0, -1, 0 } },
    point_radius = spacing / 2,
  },
  output = { fps = 100, frames = 50 },
}
