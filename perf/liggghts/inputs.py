"""Writing one Scene (scenes.py) as an odem case (case.toml, a particle file for a bed) and as a
LIGGGHTS 3.8 input script with its read_data file. Every number is written with repr: the
shortest text that reads back to the same double, in both codes."""
import math

import numpy as np

from scenes import STEEL_STEEL

def f17(x):
    """A float that reads back to the same double (repr: shortest round trip; also TOML)."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"non-finite value {x}")
    return repr(x)


def vec(v):
    return "[" + ", ".join(f17(c) for c in v) + "]"


def used_pairs(scene):
    """The material pairs odem requires (and accepts): particle-particle and particle-wall."""
    particle = sorted({b.material for b in scene.blocks})
    wall = sorted({w.material for w in scene.walls})
    pairs = []
    for i, a in enumerate(particle):
        for b in particle[i:]:
            pairs.append((a, b))
        for b in wall:
            if b not in particle:
                pairs.append((a, b))
    return pairs


def write_odem_case(scene, folder):
    """case.toml (+ a particle file for each `as_file` block) in folder; returns the case path."""
    L = [f"# Written by perf/liggghts/compare.py: scene {scene.name}.",
         f"# {scene.description}", f'name = "{scene.name}"', "", "[simulation]",
         f"dt = {f17(scene.dt)}", f"steps = {scene.steps}", f"gravity = {vec(scene.gravity)}",
         f"skin = {f17(scene.skin)}",
         "max_energy_growth = 0.0      # no guard: the comparison wants every step",
         "", "[domain]", f"min = {vec(scene.domain[0])}", f"max = {vec(scene.domain[1])}", "",
         "[contact]", f'normal = "{scene.normal}"', f'rolling = "{scene.rolling}"']
    if scene.normal == "hooke":
        L.append(f"characteristic_velocity = {f17(scene.characteristic_velocity)}")
    if scene.rolling == "epsd3":
        L.append(f"rolling_stiffness = {f17(scene.rolling_stiffness)}")
    for m in scene.materials:
        L += ["", "[[material]]", f'name = "{m.name}"', f"youngs_modulus = {f17(m.youngs_modulus)}",
              f"poisson_ratio = {f17(m.poisson_ratio)}", f"density = {f17(m.density)}"]
    for a, b in used_pairs(scene):
        p = scene.pairs[frozenset([a, b])]
        L += ["", "[[pair]]", f'materials = ["{a}", "{b}"]', f"restitution = {f17(p.restitution)}",
              f"friction = {f17(p.friction)}", f"rolling_friction = {f17(p.rolling_friction)}"]
        if scene.rolling == "epsd3":
            L.append(f"rolling_viscous_damping = {f17(p.rolling_viscous_damping)}")
    for w in scene.walls:
        L += ["", "[[wall]]"]
        if w.kind == "zplane":
            L += ['type = "plane"', f"point = {vec([0, 0, w.z])}", "normal = [0.0, 0.0, 1.0]"]
        else:
            L += ['type = "cylinder"', f"center = {vec(w.center)}", f"radius = {f17(w.radius)}"]
        L.append(f'material = "{w.material}"')
    for k, b in enumerate(scene.blocks):
        L += ["", "[[particles]]", f'material = "{b.material}"']
        if b.as_file:
            if np.any(b.velocities) or np.any(b.omegas):
                raise ValueError("a particle file block must start at rest")
            name = f"particles_{k}.txt"
            with open(folder / name, "w") as f:
                f.write(f"# scene {scene.name}: x y z radius (m), odem ids from the block start\n")
                for x, r in zip(b.positions, b.radii):
                    f.write(f"{f17(x[0])} {f17(x[1])} {f17(x[2])} {f17(r)}\n")
            L.append(f'file = "{name}"')
        else:
            L.append("position = [" + ", ".join(vec(x) for x in b.positions) + "]")
            L.append("radius = [" + ", ".join(f17(r) for r in b.radii) + "]")
            L.append("velocity = [" + ", ".join(vec(v) for v in b.velocities) + "]")
            L.append("angular_velocity = [" + ", ".join(vec(w) for w in b.omegas) + "]")
    L += ["", "[output]", 'dir = "out"', f"track = [{', '.join(map(str, scene.tracked_ids()))}]",
          f"track_every = {scene.every}", "snapshot_every = 0.0", "checkpoint_wall_interval = 0.0",
          ""]
    case = folder / "case.toml"
    case.write_text("\n".join(L))
    return case


def perturbed_particle(scene):
    """The odem id whose speed --perturb changes: the projectile, else particle 0."""
    return scene.projectile if scene.projectile >= 0 else 0


def write_liggghts_data(scene, folder, perturb=0.0):
    """data.liggghts: the box, then Atoms (id type diameter density x y z) and Velocities
    (id vx vy vz wx wy wz), ids = odem id + 1. perturb: the velocity of perturbed_particle()
    times (1 + perturb) (the perturbation floor)."""
    ntypes = len(scene.materials)
    with open(folder / "data.liggghts", "w") as f:
        f.write(f"LIGGGHTS data file written by perf/liggghts/compare.py: scene {scene.name}\n\n")
        f.write(f"{scene.count()} atoms\n{ntypes} atom types\n\n")
        lo, hi = scene.domain
        for d, name in enumerate("xyz"):
            f.write(f"{f17(lo[d])} {f17(hi[d])} {name}lo {name}hi\n")
        f.write("\nAtoms\n\n")
        gid = 0
        for b in scene.blocks:
            t, rho = scene.type_of(b.material), scene.material(b.material).density
            for x, r in zip(b.positions, b.radii):
                gid += 1   # LIGGGHTS: id type diameter density x y z (diameter 2r: exact)
                f.write(f"{gid} {t} {f17(2.0 * r)} {f17(rho)} {f17(x[0])} {f17(x[1])} {f17(x[2])}\n")
        f.write("\nVelocities\n\n")
        gid = 0
        for b in scene.blocks:
            for v, w in zip(b.velocities, b.omegas):
                gid += 1
                if perturb and gid - 1 == perturbed_particle(scene):
                    v = [c * (1.0 + perturb) for c in v]
                f.write(f"{gid} " + " ".join(f17(c) for c in (*v, *w)) + "\n")


def write_liggghts_inputs(scene, folder):
    """in.liggghts and data.liggghts in folder."""
    write_liggghts_data(scene, folder)
    ntypes = len(scene.materials)

    def per_type(attr):
        return " ".join(f17(getattr(m, attr)) for m in scene.materials)

    def per_pair(attr):
        vals = []
        for a in scene.materials:
            for b in scene.materials:
                p = scene.pairs.get(frozenset([a.name, b.name]))
                # a pair that cannot touch still needs a matrix entry: any valid value
                vals.append(getattr(p, attr) if p else getattr(STEEL_STEEL, attr))
        return f"{ntypes} " + " ".join(f17(v) for v in vals)

    roll = "" if scene.rolling == "none" else f" rolling_friction {scene.rolling}"
    model = f"model {scene.normal} tangential history{roll}"
    L = [f"# Written by perf/liggghts/compare.py: scene {scene.name}.",
         f"# {scene.description}",
         "units si", "atom_style granular", "atom_modify map array", "boundary f f f",
         "newton off", "communicate single vel yes"]
    if any(m.youngs_modulus > 1e9 for m in scene.materials):
        L.append("hard_particles yes           # LIGGGHTS refuses E > 1e9 Pa in SI units without it")
    L += ["read_data data.liggghts", "",
         f"neighbor {f17(scene.skin)} bin", "neigh_modify delay 0", "",
         f"fix m1 all property/global youngsModulus peratomtype {per_type('youngs_modulus')}",
         f"fix m2 all property/global poissonsRatio peratomtype {per_type('poisson_ratio')}",
         f"fix m3 all property/global coefficientRestitution peratomtypepair {per_pair('restitution')}",
         f"fix m4 all property/global coefficientFriction peratomtypepair {per_pair('friction')}",
         "fix m5 all property/global coefficientRollingFriction peratomtypepair "
         f"{per_pair('rolling_friction')}"]
    if scene.normal == "hooke":
        L.append("fix m8 all property/global characteristicVelocity scalar "
                 f"{f17(scene.characteristic_velocity)}")
    if scene.rolling == "epsd3":
        L += ["fix m6 all property/global coefficientRollingViscousDamping peratomtypepair "
              f"{per_pair('rolling_viscous_damping')}",
              f"fix m7 all property/global rollingStiffness scalar {f17(scene.rolling_stiffness)}"]
    L += ["", f"pair_style gran {model}", "pair_coeff * *", "", f"timestep {f17(scene.dt)}"]
    g = np.array(scene.gravity, float)
    if np.any(g):
        gm = float(np.linalg.norm(g))
        L.append(f"fix grav all gravity {f17(gm)} vector " + " ".join(f17(c / gm) for c in g))
    for k, w in enumerate(scene.walls):
        t = scene.type_of(w.material)
        if w.kind == "zplane":
            prim = f"zplane {f17(w.z)}"
        else:
            prim = f"zcylinder {f17(w.radius)} {f17(w.center[0])} {f17(w.center[1])}"
        L.append(f"fix wall{k} all wall/gran {model} primitive type {t} {prim}")
    L += ["fix integr all nve/sphere", "",
          "compute ke all ke", "compute rke all erotate/sphere"]
    thermo = "step atoms c_ke c_rke"
    if scene.projectile >= 0:
        L += [f"group bed id <> 1 {scene.projectile}", f"group proj id {scene.projectile + 1}",
              "compute kebed bed ke", "compute rkebed bed erotate/sphere"]
        thermo += " c_kebed c_rkebed"
    ids = " ".join(str(i + 1) for i in scene.tracked_ids())
    cols = "id x y z vx vy vz omegax omegay omegaz"
    L += [f"thermo_style custom {thermo}", f"thermo {scene.every}",
          "thermo_modify norm no lost ignore format float %.17g", "",
          f"group track id {ids}",
          f"dump track track custom {scene.every} dump.track {cols}",
          'dump_modify track format "%d' + " %.17g" * 9 + '"', "",
          f"run {scene.steps}", ""]
    (folder / "in.liggghts").write_text("\n".join(L))


