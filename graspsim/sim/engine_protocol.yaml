# The contact and solver settings of both physics engines, each with its reason.
# Shared settings (timestep, solver iterations, gravity, friction of the hand, pad torsional
# friction, minimum link inertia) are PhysicsSettings in graspsim/sim/engine.py and apply to both.
# The MuJoCo engine (graspsim/sim/mujoco_world.py) reads this file; the PyBullet values are
# written in graspsim/sim/world.py and repeated here so the two stand side by side.

# friction of the table plane; both engines multiply it with the object's lateral friction
# (pybullet's rule mu = mu_a * mu_b; MuJoCo pairs carry the product explicitly)
table_friction: 0.5
# pybullet's position motor aims at speed gain/dt * (target - q) with positionGain 0.1 at
# 240 Hz, i.e. 24 /s, capped at the joint's velocity limit; the MuJoCo drives use the same law
motor_gain: 24.0

pybullet:
  solver: sequential impulse (btMultiBody), numSolverIterations = PhysicsSettings.solver_iterations
  # measured on the pinch rig (graspsim/sim/pinch_rig.py): a tangential load slips at mu N
  # along an axis and at 45 deg alike (a disc, not a pyramid), and a twist at gamma N whatever
  # tangential load the contact carries (up to 0.9 mu N measured)
  friction_cone: sliding within mu N (a disc), torsion within gamma N, bounded apart
  lateral_friction: mu_hand * mu_object (pybullet multiplies the two bodies' coefficients)
  torsional_friction: pad * mu_object + spinning_object * mu_pad on the finger pads (tip links)
  rolling_friction: the object's rolling coefficient
  palm: JOINT_FIXED constraint to a moved target, maxForce PhysicsSettings.palm_max_force
  couplings: follower motor targets ratio * leader target + offset (URDF <mimic> is ignored)
  self_collision: off (loadURDF without URDF_USE_SELF_COLLISION)

mujoco:
  # Newton with elliptic cones and a high impratio: the setting of BODex/DexGraspBench and of
  # Menagerie's dexterous hands (facts.md); high impratio needs elliptic cones (MuJoCo issue 786)
  solver: newton
  cone: elliptic
  impratio: 10.0
  ls_iterations: 10
  # implicitfast: velocity-dependent forces integrated implicitly (the drives themselves are
  # constraints, solved implicitly by any integrator)
  integrator: implicitfast
  # The friction law, matched to pybullet's on the two-pad pinch rig of
  # graspsim/sim/pinch_rig.py (5 N, mu 0.8, gamma 2 mm; tests/sim/test_pinch_rig.py), as the
  # load at slip over pybullet's limit (2 mu N across, 2 gamma N twist):
  #                          twist  across  twist with 0.5 / 0.9 of 2 mu N held across
  #   pybullet               1.01   1.01    1.01 / 1.01  (sliding and torsion bounded apart)
  #   elliptic, no no-slip   0.37   1.01    0.40 / none in 4 s (friction creeps)
  #   pyramidal, no no-slip  0.22   0.85    0.23 / 0.02  (0.65 across at 45 deg)
  #   elliptic + no-slip     1.01   1.02    0.88 / 0.45  (one budget: sqrt(1 - 0.5^2))
  #   + friction_law         1.01   1.02    1.01 / 1.01
  # The no-slip pass (a second, friction-only solve each step) makes a contact stick until
  # its load reaches the cone, as pybullet's does. Without it MuJoCo's soft friction creeps
  # under any load (its rows only damp velocity): on experiments/hands.yaml the BH3 card
  # lateral pinch held 3/10 and the SAH can_66 cylindrical 0/10 in MuJoCo (pybullet: 10/10
  # and 7/10): their objects had crept, not slipped; with the pass 10/10 and 10/10. Three
  # iterations measured the same on the rig, 30 no better; the pass costs little.
  noslip_iterations: 10
  # cylinder: pybullet's law (sliding within mu N and torsion within gamma N, apart) on
  # MuJoCo's elliptic cone, which shares one budget between them: before each step a pair's
  # sliding and torsional coefficients are scaled by |(u, v)| / max(u, v) (1 to sqrt 2), u
  # and v the fractions of mu N and gamma N its contact used in the last step, so that the
  # ellipsoid reaches the cylinder along the load (pure sliding or twist: MuJoCo's own cone).
  # (ellipsoid: MuJoCo's cone as it is.) The pyramidal cone cannot be matched by a scale: it
  # bounds |f1|/mu + |f2|/mu + |tau|/gamma, narrower than the disc along the diagonals.
  friction_law: cylinder
  # steps between the law's updates (the scales hold in between): the update is Python over
  # the pad contacts, and every step it cost 30 % of MuJoCo's step rate (SAH trials; every
  # 4th step: 10 %); on the rig every 4th step matches as every step does (within 3 %)
  friction_law_every: 4
  # condim 4: sliding friction plus torsional (soft-finger) friction, no rolling; hand-object
  # and object-table contacts are explicit pairs carrying pybullet's friction combination
  condim: 4
  # The drives (finger joints and the palm's slides) are pybullet's motor as a constraint.
  # pybullet's position motor and its fixed palm constraint are velocity constraints solved
  # with the contacts: the joint is made to move at speed gain * error (capped at the velocity
  # limit), with any torque up to the cap. Measured step responses (sah, gravity off): a joint
  # covers 10 % of its error per step (0.1 / dt = 24 /s), the palm 20 % (0.2 / dt = 48 /s),
  # both without overshoot. Such a drive holds its posture against any load below the cap (no
  # static error): a stalled finger presses with the full cap, a force-limited grip at the
  # stalled posture keeps pressing. In MuJoCo each driven joint is tied by a fixed tendon to a
  # rotor joint whose speed is set every step to the pybullet law; the tendon's friction loss
  # is the cap, so the joint follows the rotor's speed with any torque up to the cap, solved
  # with the contacts (implicit: stable on gram-light phalanges).
  # Replaced (measured, every suited case of sah, bh3, human, seeds 0-1): a capped position
  # servo on a joint damped by cap / vmax, which has a static error of load / (24 cap / vmax):
  # a force-limited grip at the stalled posture pressed 2-5 N where pybullet's pressed 18 N
  # (sah card lateral pinch), and the palm, a critically damped PD servo (84 rad/s), rose
  # 2-5 mm off its target when fingers met the table (pybullet's: 0.1 mm) and rang at its
  # natural period in the lift; stiffening the PD palm (150-400 rad/s) lost more SAH lifts.
  palm_rate: 48.0
  # kg m^2 (kg for the palm's slides) of each rotor: a cap of 500 N changes a rotor's speed
  # by at most 500 / 1e4 * dt = 0.2 mm/s in a step, so the rotor runs at the speed it is set to
  drive_armature: 10000.0
  # the drive's friction-loss constraint as stiff as MuJoCo allows (time constant 2 dt, the
  # floor; impedance 0.99): pybullet's motor constraint is hard
  drive_solref: [0.008334, 1.0]
  drive_solimp: [0.99, 0.99, 0.001, 0.5, 2.0]
  # kg m^2 of rotor inertia per joint (0: the links' inertia, raised to min_link_inertia, as in
  # pybullet)
  armature: 0.0
  # couplings: every joint has its own drive, a follower's target ratio * leader target +
  # offset, as in pybullet (which ignores <mimic>); the URDF's mimic equalities are dropped.
  # Measured in pybullet: a coupled distal joint is not held to its leader (sah can_66
  # cylindrical: index outer 0.54 rad, distal 1.05 rad at the end of the squeeze).
  # contact softness of every contact (hand-object, object-table, hand-table): solref (time
  # constant s, damping ratio), solimp (d0, dwidth, width m, midpoint, power). MuJoCo's
  # default (0.02 s, 0.9-0.95) let the SAH's fingers sink 4-8 mm into a can under the grip
  # (measured: can_66 cylindrical, end of the squeeze) where pybullet's sink 0.0-1.4 mm: the
  # fingertip capsules are 9 mm in radius, so the grasp's geometry changed. The time constant
  # is MuJoCo's floor (2 dt): a steady penetration of (1 - d) / d * a0 * (2 dt)^2 ~ 1 mm for a
  # phalanx pressing with tens of N. Measured against pybullet once the drives matched
  # (sah, bh3, human, every suited case, seeds 0-2, 108 trials): impedance 0.95 agreed on
  # 86 %, 0.99 on 84 % (0.2 mm: harder than pybullet's), 0.9-0.95 with 0.02 s on 84 %.
  contact_solref: [0.008334, 1.0]
  contact_solimp: [0.95, 0.95, 0.001, 0.5, 2.0]
  self_collision: off (hand geoms collide with the table only; hand-object contacts are pairs)
