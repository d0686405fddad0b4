"""The scenes of perf/liggghts/compare.py: one definition per scene (particles, materials, pair
table, walls, gravity, dt, skin, domain, tracked ids) from which inputs.py writes both the odem
case and the LIGGGHTS input, so the two cannot drift apart. odem ids are 0, 1, ... in block
order; the LIGGGHTS atom id is the odem id + 1; a material's LIGGGHTS atom type is its index in
Scene.materials + 1."""
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent.parent
DEFAULT_BED = ROOT.parent / "shared" / "beds" / "bed_50000.txt"

@dataclass
class Material:
    name: str
    youngs_modulus: float
    poisson_ratio: float
    density: float


@dataclass
class PairProps:
    restitution: float
    friction: float
    rolling_friction: float
    rolling_viscous_damping: float = 0.3   # epsd3 only (eta_r)


@dataclass
class Wall:
    kind: str               # "zplane" (particles above z) or "zcylinder" (particles inside)
    material: str
    z: float = 0.0          # zplane
    radius: float = 0.0     # zcylinder
    center: tuple = (0.0, 0.0)


@dataclass
class Block:
    """Particles of one material, in global-id order. `as_file` writes them to a .txt particle
    file for odem (a bed; velocities must then be zero)."""
    material: str
    positions: np.ndarray   # (n, 3)
    radii: np.ndarray       # (n,)
    velocities: np.ndarray  # (n, 3)
    omegas: np.ndarray      # (n, 3)
    as_file: bool = False


@dataclass
class Scene:
    name: str
    description: str
    materials: list          # [Material]; LIGGGHTS atom type = index + 1
    pairs: dict              # frozenset({name_a, name_b}) -> PairProps
    walls: list              # [Wall]
    blocks: list             # [Block]; odem ids 0.. in block order, LIGGGHTS id = odem id + 1
    gravity: tuple
    dt: float
    steps: int
    every: int
    skin: float
    domain: tuple            # ((xlo, ylo, zlo), (xhi, yhi, zhi))
    track: dict              # label -> [odem ids]; a label's columns are the max over its ids
    rolling: str = "epsd2"
    rolling_stiffness: float = 2.25  # epsd3's k_rs (LIGGGHTS rollingStiffness)
    normal: str = "hertz"            # normal model: hertz or hooke
    characteristic_velocity: float = 1.0  # hooke's V (m/s; LIGGGHTS characteristicVelocity)
    projectile: int = -1     # odem id of the projectile (bed-only energies), -1: none
    print_steps: tuple = (100, 1000, 2000, 5000)
    notes: list = field(default_factory=list)

    def material(self, name):
        return next(m for m in self.materials if m.name == name)

    def type_of(self, name):
        return 1 + [m.name for m in self.materials].index(name)

    def count(self):
        return sum(len(b.radii) for b in self.blocks)

    def tracked_ids(self):
        ids = []
        for group in self.track.values():
            ids += [i for i in group if i not in ids]
        return ids

    def particle(self, gid):
        """(material, position, radius, velocity, omega) of odem id gid."""
        for b in self.blocks:
            if gid < len(b.radii):
                return b.material, b.positions[gid], b.radii[gid], b.velocities[gid], b.omegas[gid]
            gid -= len(b.radii)
        raise IndexError(gid)


SAND = Material("sand", 1e8, 0.3, 2600.0)
# The bed README gives the walls' E and nu but no density; 7800 kg/m^3 for the steel projectile.
STEEL = Material("steel", 2e11, 0.3, 7800.0)
SAND_SAND = PairProps(restitution=0.6, friction=0.52, rolling_friction=0.3)
SAND_STEEL = PairProps(restitution=0.6, friction=0.5, rolling_friction=0.05)
STEEL_STEEL = PairProps(restitution=0.6, friction=0.5, rolling_friction=0.05)
BED_PAIRS = {frozenset(["sand"]): SAND_SAND, frozenset(["sand", "steel"]): SAND_STEEL,
             frozenset(["steel"]): STEEL_STEEL}


def one_block(material, positions, radii, velocities, omegas):
    return Block(material, np.array(positions, float), np.array(radii, float),
                 np.array(velocities, float), np.array(omegas, float))


def scene_pair_normal(args):
    r, gap, v = 0.5e-3, 5e-6, 0.5           # touch after gap / (2 v) = 5e-6 s = 50 steps
    x = r + 0.5 * gap
    return Scene(
        "pair_normal",
        "two 1-mm grains head-on at 0.5 m/s each along x, no gravity (normal Hertz only)",
        [SAND], {frozenset(["sand"]): SAND_SAND}, [],
        [one_block("sand", [[-x, 0, 0], [x, 0, 0]], [r, r], [[v, 0, 0], [-v, 0, 0]],
                   [[0, 0, 0], [0, 0, 0]])],
        gravity=(0.0, 0.0, 0.0), dt=1e-7, steps=1000, every=10, skin=1e-4,
        domain=((-3e-3, -1.5e-3, -1.5e-3), (3e-3, 1.5e-3, 1.5e-3)),
        track={"p0": [0], "p1": [1]}, print_steps=(50, 100, 200, 300, 400, 500, 1000))


def scene_pair_oblique_spin(args):
    ra, rb = 0.5e-3, 0.6e-3
    v_rel = np.array([0.4, 0.15, -0.3])     # velocity of a relative to b
    n = np.array([1.0, -0.2, 0.1])
    n /= np.linalg.norm(n)                   # from a to b at first touch, 50 deg off v_rel
    t0 = 40 * 1e-7                           # they touch after 40 steps
    xa = np.zeros(3)
    xb = xa + (ra + rb) * n + v_rel * t0     # b - a = (ra + rb) n at t0
    return Scene(
        "pair_oblique_spin",
        "grains of r = 0.5 and 0.6 mm, oblique impact (v_rel = (0.4, 0.15, -0.3) m/s, 50 deg "
        "off the normal) with spins (50,-20,30) and (-10,40,5) rad/s, no gravity",
        [SAND], {frozenset(["sand"]): SAND_SAND}, [],
        [one_block("sand", [xa, xb], [ra, rb], [0.5 * v_rel, -0.5 * v_rel],
                   [[50, -20, 30], [-10, 40, 5]])],
        gravity=(0.0, 0.0, 0.0), dt=1e-7, steps=1000, every=10, skin=1e-4,
        domain=((-2e-3, -2e-3, -2e-3), (4e-3, 2e-3, 2e-3)),
        track={"p0": [0], "p1": [1]}, print_steps=(50, 100, 200, 300, 400, 500, 1000))


def scene_plane_bounce(args):
    r = 0.5e-3
    return Scene(
        "plane_bounce",
        "one 1-mm grain touching a steel plane z = 0 (z = r), v = (0.3, 0.1, -0.05) m/s, "
        "w = (50, -20, 30) rad/s, gravity",
        [SAND, STEEL], {frozenset(["sand"]): SAND_SAND, frozenset(["sand", "steel"]): SAND_STEEL},
        [Wall("zplane", "steel", z=0.0)],
        [one_block("sand", [[0, 0, r]], [r], [[0.3, 0.1, -0.05]], [[50, -20, 30]])],
        gravity=(0.0, 0.0, -9.81), dt=1e-7, steps=2000, every=10, skin=1e-4,
        domain=((-2e-3, -2e-3, -1e-3), (2e-3, 2e-3, 3e-3)),
        track={"p0": [0]}, print_steps=(50, 100, 200, 400, 600, 800, 1000, 2000))


def scene_cylinder_slide(args):
    r, big_r = 0.5e-3, 0.02
    x = big_r - r - 2e-7                     # 2e-7 m from the cylinder: touches after 40 steps
    return Scene(
        "cylinder_slide",
        "one 1-mm grain on the floor z = 0 (touching) against the inside of the z-cylinder "
        "R = 0.02 m (gap 0.2 um), v = (0.005, 0.2, 0) m/s (into the wall, along it), "
        "w = (10, -30, 40) rad/s, gravity",
        [SAND, STEEL], {frozenset(["sand"]): SAND_SAND, frozenset(["sand", "steel"]): SAND_STEEL},
        [Wall("zplane", "steel", z=0.0), Wall("zcylinder", "steel", radius=big_r)],
        [one_block("sand", [[x, 0, r]], [r], [[0.005, 0.2, 0.0]], [[10, -30, 40]])],
        gravity=(0.0, 0.0, -9.81), dt=1e-7, steps=2000, every=10, skin=1e-4,
        domain=((-0.021, -0.021, -1e-3), (0.021, 0.021, 3e-3)),
        track={"p0": [0]}, print_steps=(50, 100, 200, 400, 600, 800, 1000, 2000))


def load_bed(path):
    path = Path(path)
    if not path.is_file():
        sys.exit(f"compare.py: the bed scenes need the settled 50k bed {path} (x y z radius per "
                 "line, row order = LIGGGHTS atom id; in the odem tree it is "
                 "../shared/beds/bed_50000.txt, which a clone does not have): pass --bed PATH")
    rows = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            if line:
                rows.append([float(w) for w in line])
    return np.array(rows)


def bed_scene(name, description, bed, args, steps, every, zmax, print_steps):
    r_p, speed, gap = 2e-3, 2.0, 1e-4
    # First contact of a sphere falling along the axis: the height of its centre when it meets
    # grain i is z_i + sqrt((r_p + r_i)^2 - rho_i^2) (rho_i: the grain's distance from the axis).
    rho2 = bed[:, 0] ** 2 + bed[:, 1] ** 2
    reach = (r_p + bed[:, 3]) ** 2 - rho2
    z_meet = np.where(reach > 0, bed[:, 2] + np.sqrt(np.maximum(reach, 0)), -np.inf)
    z_p = float(z_meet.max() + gap)          # first contact after exactly `gap` of fall
    first = [int(i) for i in np.argsort(-z_meet)[:4]]   # the first four grains it meets
    n = len(bed)
    zeros = np.zeros((n, 3))
    blocks = [Block("sand", bed[:, :3].copy(), bed[:, 3].copy(), zeros, zeros.copy(),
                    as_file=True),
              one_block("steel", [[0, 0, z_p]], [r_p], [[0, 0, -speed]], [[0, 0, 0]])]
    top = float((bed[:, 2] + bed[:, 3]).max())
    return Scene(
        name, description + f"; {n} grains, bed top max(z+r) = {top:.6g} m; 4-mm steel sphere "
        f"(rho {STEEL.density:g}) at z = {z_p:.6g} m falling at {speed:g} m/s, first contact "
        f"after {gap * 1e3:g} mm of fall",
        [SAND, STEEL], BED_PAIRS,
        [Wall("zplane", "steel", z=0.0), Wall("zcylinder", "steel", radius=0.02)],
        blocks, gravity=(0.0, 0.0, -9.81), dt=1e-7, steps=steps, every=every, skin=2e-4,
        domain=((-0.021, -0.021, -0.001), (0.021, 0.021, zmax)),
        track={"proj": [n], "bed": first}, projectile=n, print_steps=print_steps,
        notes=[f"tracked bed grains (odem ids) {first}: the first four the projectile meets"])


def scene_bed_slice(args):
    bed = load_bed(args.bed)
    bed = bed[bed[:, 2] < 0.006]
    return bed_scene("bed_slice", "the grains of the 50k bed with z < 0.006 m (in file order), "
                     "floor + cylinder R = 0.02 m of steel", bed, args, 2000, 10, 0.02,
                     (100, 500, 600, 800, 1000, 2000, 5000))


def scene_bed_50k(args):
    bed = load_bed(args.bed)
    return bed_scene("bed_50k", "the settled 50k bed of shared/beds/README.md, floor + cylinder "
                     "R = 0.02 m of steel", bed, args, 5000, 100, 0.05,
                     (100, 500, 1000, 2000, 5000))


SCENES = {
    "pair_normal": scene_pair_normal,
    "pair_oblique_spin": scene_pair_oblique_spin,
    "plane_bounce": scene_plane_bounce,
    "cylinder_slide": scene_cylinder_slide,
    "bed_slice": scene_bed_slice,
    "bed_50k": scene_bed_50k,
}
NEEDS_BED = {"bed_slice", "bed_50k"}
SCENE_SUMMARY = {
    "pair_normal": "two 1-mm grains head-on, 0.5 m/s each, no gravity (1000 steps, every 10)",
    "pair_oblique_spin": "r 0.5 / 0.6 mm, oblique impact with spins, no gravity (1000, 10)",
    "plane_bounce": "1-mm grain on a steel plane, sliding and spinning, gravity (2000, 10)",
    "cylinder_slide": "1-mm grain on the floor against the cylinder wall, spinning (2000, 10)",
    "bed_slice": "50k-bed grains with z < 6 mm (7153) + 4-mm steel sphere at 2 m/s (2000, 10; "
                 "needs --bed)",
    "bed_50k": "the 50k settled bed + 4-mm steel sphere at 2 m/s (5000, 100; needs --bed; long)",
}


