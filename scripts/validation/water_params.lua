-- Solver parameters shared by the water validation scenes (include("water_params.lua")).
-- Both equations of state get the same speed of sound: Tait through c0, the linear law
-- P = K (rho - rho0) through K = c0^2. Only what these flows need: no obstacles and no extra
-- wall repulsion (the planes' mirrored pressure holds the fluid).
--
-- The fluid is water: kinematic viscosity nu (water's 1e-6 m^2/s by default). The weakly
-- compressible solver is stabilised by its density diffusion and Monaghan's artificial viscosity
-- on approaching pairs (the water preset's); DFSPH needs neither. alpha > 0 adds the older laminar
-- artificial viscosity nu = alpha h c0 / 8 (h = 2 spacings) for comparison.
return function(spacing, c0, g, opts)
  local dfsph = opts.solver == 1
  return {
    solver = dfsph and "dfsph" or "wcsph",
    sound_speed = c0,
    viscosity = opts.nu + opts.alpha * 2 * spacing * c0 / 8,
    stiffness = c0 * c0,
    gravity = { 0, -g, 0 },
    density = opts.summation and "summation" or "continuity",
    artificial_viscosity = opts.monaghan,
    use_obstacles = false,
    use_boundary_repulsion = false,
  }
end
