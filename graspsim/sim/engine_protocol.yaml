# The contact and solver settings of both physics engines, each with its reason.
# Shared settings (timestep, solver iterations, gravity, friction of the hand, pad torsional
# friction, minimum link inertia) are PhysicsSettings in graspsim/sim/engine.py and apply to both.
# The MuJoCo engine (graspsim/sim/mujoco_world.py) reads this file; the PyBullet values are
# written in graspsim/sim/world.py and repeated here so the two stand side by side.

# friction of the table plane; both engines multiply it with the object's lateral friction
# (pybullet's rule mu = mu_a * mu_b; MuJoCo pairs carry the product explicitly)
table_friction: 0.5
# pybullet's position motor aims at speed gain/dt * (target - q) with positionGain 0.1 at
# 240 Hz, i.e. 24 /s, capped at the joint's velocity limit; the MuJoCo servo uses the same law
motor_gain: 24.0

pybullet:
  solver: sequential impulse (btMultiBody), numSolverIterations = PhysicsSettings.solver_iterations
  friction_cone: pyramid (pybullet's only cone)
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
  # implicitfast: the servo's damping (velocity feedback) is integrated implicitly, so a stiff
  # servo on gram-light phalanges stays stable at 240 Hz
  integrator: implicitfast
  # 0: noslip post-processing costs a second solve per step; measured not needed for holding
  noslip_iterations: 0
  # condim 4: sliding friction plus torsional (soft-finger) friction, no rolling; hand-object
  # and object-table contacts are explicit pairs carrying pybullet's friction combination
  condim: 4
  # the joint servo follows pybullet's motor law: aim at speed motor_gain * error, at most the
  # joint's velocity limit, with torque at most the cap in force. A position actuator
  # (kp = motor_gain * damping, force clamped at the cap) on a joint with damping cap / vmax:
  # saturated, it runs at vmax; stalled, it presses with the cap; near the target it moves at
  # motor_gain * error. The damping is integrated implicitly (implicitfast), so gram-light
  # phalanges stay stable. Tried first: a stiff velocity actuator (kv = 20 * effort) chattered
  # at +-100 rad/s on the bh3 (clamped at its cap its damping is no longer implicit, and a
  # 1 N m cap on a 1e-4 kg m^2 phalanx changes the speed by 40 rad/s per step); an explicit
  # per-step torque from the mass-matrix diagonal oscillated between a finger's joints.
  # kg m^2 of rotor inertia per joint (0: the links' inertia, raised to min_link_inertia, as in
  # pybullet)
  armature: 0.0
  # the palm: its link slides along its own axes, each slide a position servo capped at
  # PhysicsSettings.palm_max_force and carrying the hand's weight; its orientation is held
  # rigidly (the body's orientation in the model is the target's). pybullet caps each row of
  # its fixed constraint at maxForce: measured, SAH plans that press the thumb into the table
  # saturate the z row at 500 N and the palm rises 7 cm; with the palm uncapped (maxForce 1e5)
  # pybullet itself lost 4 of its 11 held SAH library cases (bottle_60 and can_66, power and
  # cylindrical), as did an uncapped MuJoCo weld to a mocap body (tried first).
  # rad/s: the palm servo's natural frequency, critically damped, its gains scaled by the
  # hand's mass (kp = m omega^2, kv = 2 m omega): 50 rad/s is about the stiffness of a MuJoCo
  # weld with the default time constant (0.02 s). Measured on the SAH library cases (seed 0):
  # kp 5e4 N/m (134 rad/s) slipped 11 of 12 in the lift, 2e4 (84 rad/s) agreed on 8 of 12.
  palm_omega: 84.0
  # equality: couplings as joint equality constraints (a coupled finger's linkage is rigid) and
  # only the leaders have servos; motor: every joint has its own servo, followers aiming at
  # ratio * leader target + offset, as in pybullet. A follower servo fighting a stiff equality
  # oscillated at +-100 rad/s (bh3 on can_66), so the two are never combined.
  couplings: equality
  coupling_solref: [0.01, 1.0]
  # a follower, with no servo of its own, gets the damping its servo would have (cap / vmax;
  # pybullet's follower motors damp it): undamped, the equality-coupled distal joints of the
  # SAH oscillated at 2-4 rad/s against the object in a chuck grip (0.3 N instead of 3 N)
  follower_damping: true
  # hand-object contact softness: MuJoCo's default solref (time constant s, damping ratio)
  # and solimp (d0, dwidth, width m, midpoint, power). Measured (every suited case, 2 seeds):
  # a 0.01 s time constant moved the agreement SAH 62 -> 67 %, BH3 83 -> 92 %, human
  # 83 -> 71 %: no better overall, so the default stays.
  contact_solref: [0.02, 1.0]
  contact_solimp: [0.9, 0.95, 0.001, 0.5, 2.0]
  self_collision: off (hand geoms collide with the table only; hand-object contacts are pairs)
