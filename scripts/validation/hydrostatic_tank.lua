-- Hydrostatic tank: water at rest in a tank, a slab a few particles deep between two planes.
-- Released from a uniform packing at the rest density, it compresses under its own weight and
-- settles. `sphsim report` compares the time-averaged pressure at the floor with the weight per
-- area rho0 g H0 (exact for any equation of state) and the settled depth with the depth the
-- equation of state predicts for that weight.

local depth_h0 = param("water_depth", 0.2, { min = 0.01, max = 10, description = "initial water depth H0, m" })
local resolution = param("resolution", 20, { min = 4, max = 200, description = "particles across the depth H0" })
local layers = param("layers", 4, { min = 1, max = 64, description = "particle layers across the slab" })
local c0_factor = param("sound_speed_factor", 10, { min = 1, max = 200,
  description = "speed of sound as a multiple of 2 sqrt(g H0)" })
local seconds = param("duration", 3.0, { min = 0.05, max = 100, description = "simulated time, s (the tank oscillates after its release; averages need a few periods)" })

local solver = param("pressure_solver", 0, { min = 0, max = 1, description = "0: wcsph, 1: dfsph" })
local nu = param("kinematic_viscosity", 0, { min = 0, max = 1, description = "kinematic viscosity added to the artificial one, m^2/s (water: 1e-6)" })
local monaghan = param("monaghan_alpha", 0, { min = 0, max = 1,
  description = "alpha of Monaghan's artificial viscosity on approaching pairs (wcsph)" })
local alpha = param("viscosity_alpha", 0.1, { min = 0, max = 1,
  description = "laminar artificial viscosity nu = alpha h c0 / 8 added to nu (the water preset's rule)" })
local warm_start = param("warm_start", 0.5, { min = 0, max = 1,
  description = "DFSPH: share of the last step's pressure each solve starts from (below 1: no bouncing on the floor)" })
local summation = param("summation_density", 1, { min = 0, max = 1,
  description = "1: the paper's summation density instead of the continuity equation (wcsph)" })

local g = 9.81
local spacing = depth_h0 / resolution
local width = depth_h0
local vmax = 2 * math.sqrt(g * depth_h0)  -- the speeds of the dam break of the same depth
local c0 = c0_factor * vmax

-- A block holds floor(size / spacing) particles per axis: the pad keeps rounding from
-- dropping a layer.
local pad = 1e-3 * spacing

local water_params = include("water_params.lua")

scene {
  name = "hydrostatic_tank",
  preset = "water",
  spacing = spacing,
  expected_speed = vmax,
  params = water_params(spacing, c0, g, { solver = solver, nu = nu, alpha = alpha, monaghan = monaghan, summation = summation == 1,
                                          warm_start = warm_start, walls = "images" }),
  domain = { min = { 0, 0, 0 }, max = { width, 2 * depth_h0, layers * spacing } },
  fluid = { block { min = { 0, 0, 0 }, max = { width + pad, depth_h0 + pad, layers * spacing + pad }, spacing = spacing } },
  render = {
    camera = { eye = { width / 2, depth_h0, 4 * width }, target = { width / 2, depth_h0 / 2, 0 }, fov = 40 },
    color_by = "pressure",
    point_radius = spacing / 2,
  },
  output = { fps = 100, frames = math.ceil(seconds * 100) },
}
