-- Solver parameters shared by the water validation scenes (include("water_params.lua")).
-- Both equations of state get the same speed of sound: Tait through c0, the linear law
-- P = K (rho - rho0) through K = c0^2. Only what these flows need: no obstacles and no extra
-- wall repulsion (the planes' mirrored pressure holds the fluid).
--
-- The viscosity is nu plus the water preset's laminar artificial one, alpha h c0 / 8 (h = 2
-- spacings). At water's viscosity (alpha = 0, nu = 1e-6) the weakly compressible solver needs
-- its stabilisation (summation = false: the continuity density with density diffusion, and
-- Monaghan's artificial viscosity on approaching pairs); DFSPH needs neither. That stabilised
-- WCSPH also needs half the water preset's Courant factor: at 0.4 (and 0.3) the Martin & Moyce
-- surge at water's viscosity blows up after it hits the far wall (res 20 and 30); at 0.2 it runs
-- to the end. opts.warm_start sets DFSPH's warm start (dfsph_warm_start; the default, 0.7, keeps
-- a column released from rest from bursting at its floor, 0.5 keeps a resting tank from bouncing
-- on it) and opts.walls its
-- wall model (dfsph_walls: "continuum", the default, for flows; "images" for pressures at walls,
-- which also renormalises DFSPH's pressure gradient: dfsph_renormalise).
return function(spacing, c0, g, opts)
  local dfsph = opts.solver == 1
  local stabilised = not dfsph and not opts.summation
  return {
    courant_factor = stabilised and 0.2 or nil,
    solver = dfsph and "dfsph" or "wcsph",
    sound_speed = c0,
    viscosity = opts.nu + opts.alpha * 2 * spacing * c0 / 8,
    stiffness = c0 * c0,
    gravity = { 0, -g, 0 },
    density = opts.summation and "summation" or "continuity",
    artificial_viscosity = opts.monaghan,
    use_obstacles = false,
    use_boundary_repulsion = false,
    dfsph_warm_start = dfsph and opts.warm_start or nil,
    dfsph_walls = dfsph and opts.walls or nil,
    dfsph_renormalise = dfsph and opts.walls == "images" or nil,
  }
end
