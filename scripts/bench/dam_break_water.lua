-- The water dam break of SPlisHSPlasH's example scene, for the benchmark's water section: a tank
-- of 4 x 3 x 1.5 m, a cube of water standing in the low-x, low-z corner on a lattice of spacing
-- 2/94 m (46 particles a side: 97,336 particles), kinematic viscosity 0.01 m^2/s.
local n = param("particles_per_side", 46, { min = 4, max = 200, description = "particles along each side of the cube" })
local solver = param("pressure_solver", 1, { min = 0, max = 1, description = "0: wcsph, 1: dfsph (the water preset's)" })
local mach = param("sound_speed_factor", 10, { min = 2, max = 40,
  description = "WCSPH: c0 = this x the surge speed sqrt(2 g side) (10: the water preset's Mach 0.1)" })
local spacing = 2 / 94
local side = n * spacing
local pad = 1e-3 * spacing
local vmax = math.sqrt(2 * 9.81 * side)  -- the surge front's speed scale

scene {
  name = "dam_break_water",
  preset = "water",
  spacing = spacing,
  expected_speed = vmax,
  params = {
    viscosity = 0.01,
    -- The bench's WCSPH rows (pressure_solver = 0) at sound_speed_factor x the surge speed; the
    -- water preset's own c0 is 10 x.
    solver = solver == 0 and "wcsph" or nil,
    sound_speed = mach ~= 10 and mach * vmax or nil,
  },
  domain = { min = { 0, 0, 0 }, max = { 4, 3, 1.5 } },
  fluid = { block { min = { 0, 0, 0 }, max = { side + pad, side + pad, side + pad }, spacing = spacing } },
  render = {
    camera = { eye = { 2, 2.5, 6 }, target = { 2, 0.5, 0.75 }, fov = 45 },
    color_by = "speed",
    point_radius = spacing / 2,
  },
  output = { fps = 60, frames = 60 },
}
