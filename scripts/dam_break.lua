-- Dam break: a column of fluid at the low-x end of a tank is held back by a wall of three
-- panels side by side along z. The middle panel lifts and the fluid escapes through the gap;
-- the side panels stay. The paper's runs use 48958, 98958 and 210504 particles:
--   sphsim scripts/dam_break.lua --set particles=98958

local N = param("particles", 20000, { min = 100, max = 5000000, description = "fluid particle count" })
local lift_speed = param("lift_speed", 2.5, { min = 0.1, max = 50, description = "speed of the middle panel, m/s" })
local lift_start = param("lift_start", 0.05, { min = 0, max = 10, description = "time the middle panel starts to lift, s" })
local surface = param("surface", 0, { min = 0, max = 1, description = "1: draw the fluid as a liquid surface, 0: as points" })
local image_width = param("image_width", 1280, { min = 160, max = 7680, description = "image width in pixels (height = 9/16 of it)" })

-- The paper's constants: h = 0.2, so particles sit about h/2 apart. The paper's fluid is soft
-- (K = 20): it behaves like an isothermal gas with a scale height K/g of about 2 m, so a column
-- much taller than that is crushed by its own weight rather than flowing like a liquid. The
-- column therefore keeps a fixed height of 1.2 m and grows in width and depth with N
-- (depth = 2 x width): w * 1.2 * 2w = N * spacing^3.
local h = 0.2
local spacing = h / 2
local height = 1.2
local w = math.sqrt(N * spacing ^ 3 / (2 * height))
local depth = 2 * w

local tank_length = 4 * w
local tank_height = 3 * height
local thick = 3 * spacing                -- panels a few particle layers thick
local wall_x = w + spacing               -- one spacing clear of the column's face
local panel_top = 1.1 * height
local lift_height = 1.2 * height         -- the middle panel stops once it is well clear

local function panel(name, z0, z1, motion)
  return box { name = name, min = { wall_x, 0, z0 }, max = { wall_x + thick, panel_top, z1 }, motion = motion }
end

local function lift(t)
  local s = math.max(0, t - lift_start)
  local y = math.min(s * lift_speed, lift_height)
  local moving = s > 0 and y < lift_height
  return { 0, y, 0 }, { 0, moving and lift_speed or 0, 0 }
end

scene {
  name = "dam_break",
  preset = "paper",
  domain = { min = { 0, 0, 0 }, max = { tank_length, tank_height, depth } },
  fluid = { block { min = { 0, 0, 0 }, max = { w, height, depth }, count = N } },
  obstacles = {
    panel("left", 0, depth / 3),
    panel("gate", depth / 3, 2 * depth / 3, lift),
    panel("right", 2 * depth / 3, depth),
  },
  render = {
    mode = surface >= 0.5 and "surface" or "points",
    camera = {
      eye = { 0.42 * tank_length, 0.75 * tank_length, depth / 2 + 1.0 * tank_length },
      target = { 0.42 * tank_length, 0.1 * tank_length, depth / 2 },
      up = { 0, 1, 0 },
      fov = 45,
    },
    color_by = "speed",
    color_ranges = { speed = { 0, 2 * math.sqrt(9.8 * height) } },   -- Ritter's front speed, 2 sqrt(g H)
    point_radius = spacing / 2,
    width = math.floor(image_width), height = math.floor(image_width * 9 / 16),
  },
  output = { fps = 120, frames = 360 },
}
