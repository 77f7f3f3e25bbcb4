"""The paper's parameter values: the one source of the defaults of scenes, biaxial cells and
verification checks (docs/model.md#default-parameters).

Tab. 1 gives the material parameters; §2–§3 give the stability limit, the biaxial loading and
the servo mass. Every default elsewhere in refdem that is "the paper's value" names a constant
of this module.
"""

YOUNGS_MODULUS = 1.0e7
"""Young's modulus Y [N/m] (2D: per metre of rod), Tab. 1."""
DENSITY = 2640.0
"""Density of the particles [kg/m²], Tab. 1."""
WALL_DENSITY = 5000.0
"""Density of the wall particles [kg/m²], Tab. 1."""
FRICTION = 0.6
"""Coulomb coefficient μ, particle–particle and particle–wall, Tab. 1."""
DAMPING = 0.3
"""Damping constant γ of eq. (3), Tab. 1."""
GRAVITY = 9.81
"""Gravitational acceleration [m/s²], downwards (§3: the arching remark implies it)."""
SERVO_MASS_FACTOR = 0.002
"""M = SERVO_MASS_FACTOR · m_total of eq. (4), §3."""
LID_SPEED = 0.01
"""Speed of the lid in the biaxial compression [m/s], §3."""
SIDE_PRESSURE = 1.0e4
"""Confining pressure σ3 on the side walls [N/m], §3."""
PARTICLES = 1400
"""Number of particles of the biaxial cell, §3."""
SAMPLE_EVERY = 1000
"""Steps between two samples of the biaxial measurement, §3."""
