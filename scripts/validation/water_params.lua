-- Solver parameters shared by the water validation scenes (include("water_params.lua")).
-- Both equations of state get the same speed of sound: Tait through c0, the linear law
-- P = K (rho - rho0) through K = c0^2. The viscosity is the water preset's artificial one,
-- nu = alpha h c0 / 8 with h = 2 spacings. Only what these flows need: no obstacles and no
-- extra wall repulsion (the planes' mirrored pressure holds the fluid).
return function(spacing, c0, alpha, g)
  return {
    sound_speed = c0,
    viscosity = alpha * 2 * spacing * c0 / 8,
    stiffness = c0 * c0,
    gravity = { 0, -g, 0 },
    use_obstacles = false,
    use_boundary_repulsion = false,
  }
end
