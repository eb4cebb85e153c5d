-- Dam break of Martin & Moyce (1952): a water column a wide and 2a high stands against the
-- wall at x = 0 on a dry bed and is released at t = 0. `sphsim report` compares its surge
-- front Z = x/a against T = t sqrt(2g/a) and its residual height at the wall H = eta/(2a)
-- against tau = t sqrt(g/a) with the measured curves (assets/reference/).
--
-- The flow is two-dimensional, so the scene is a slab a few particles deep between two planes:
-- the planes act as mirrored fluid (WallIntegrals.h) and exert no friction, so the slab behaves
-- like a 2D cut through a wide channel at a fraction of the cost of a 3D column. The scene
-- gives the physics and the geometry only: the water preset chooses the solver and its settings
-- (`sphsim report` varies them one a row).

local a = param("column_width", 0.1, { min = 0.01, max = 10, description = "column width a, m (height 2a)" })
local resolution = param("resolution", 20, { min = 4, max = 200, description = "particles across the column width a" })
local layers = param("layers", 4, { min = 1, max = 64, description = "particle layers across the slab" })
local duration = param("duration", 7.5, { min = 0.1, max = 50, description = "simulated time in units of sqrt(a/g)" })

local g = 9.81
local spacing = a / resolution
local depth = layers * spacing
-- Ritter's shallow-water front speed for the initial depth 2a bounds every speed in the flow.
local vmax = 2 * math.sqrt(g * 2 * a)
-- The tank is long enough that the surge reflected from its far end does not reach the back
-- wall before the last measured residual height (tau = 7.4).
local length = 15 * a
-- A block holds floor(size / spacing) particles per axis: the pad keeps rounding from
-- dropping a layer.
local pad = 1e-3 * spacing

scene {
  name = "dam_break_martin_moyce",
  preset = "water",
  spacing = spacing,
  expected_speed = vmax,
  params = { gravity = { 0, -g, 0 } },
  domain = { min = { 0, 0, 0 }, max = { length, 4 * a, depth } },
  fluid = { block { min = { 0, 0, 0 }, max = { a + pad, 2 * a + pad, depth + pad }, spacing = spacing } },
  render = {
    camera = { eye = { 3 * a, 1.5 * a, 12 * a }, target = { 3 * a, 0.8 * a, depth / 2 }, fov = 40 },
    color_by = "speed",
    color_ranges = { speed = { 0, vmax } },
    point_radius = spacing / 2,
  },
  -- A frame every 1/40 of sqrt(a/g): the front is sampled every 0.035 in T.
  output = { fps = 40 / math.sqrt(a / g), frames = math.ceil(duration * 40) },
}
