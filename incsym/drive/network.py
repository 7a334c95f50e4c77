"""Build a world's SUMO network with netconvert, from plain XML that incsym writes.

The road is a four-armed junction at the origin: the approach comes from the
west (the car's road, ending at the stop line), the exit leaves to the east,
and a two-way crossing road runs from south to north. incsym writes the plain
node, edge and connection files (``.nod.xml``, ``.edg.xml``, ``.con.xml``)
into a private temporary folder and lets netconvert build ``world.net.xml``;
for a traffic light a second netconvert pass reads that net and a
``.tll.xml`` with the world's phase program, written for the link indices
netconvert chose. No net file is written by hand or shipped. The routes
(``world.rou.xml``) hold the car and the crossing flows; each episode only
changes SUMO's seed. The geometry the episodes need (the car's stop line,
the conflict points with each crossing lane) is read back with sumolib.
"""

from __future__ import annotations

import subprocess
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from incsym.drive import sumo
from incsym.drive.world import DriveWorld
from incsym.errors import SumoError

EGO = "ego"
APPROACH, EXIT = "approach", "exit"
#: Crossing edges per origin: (into the junction, out of it).
CROSS_EDGES = {"south": ("south_in", "north_out"), "north": ("north_in", "south_out")}
_NODE_TYPE = {"traffic_light": "traffic_light", "priority_stop": "priority_stop",
              "allway_stop": "allway_stop", "yield": "priority", "priority": "priority"}
_STATE = {"green": "G", "yellow": "y", "red": "r"}


@dataclass(frozen=True)
class Conflict:
    """Where the car's path crosses the lane of crossing traffic from `origin`."""

    origin: str
    ego_s: float  # metres from the car's stop line to the conflict point, along its path
    x: float  # the conflict point
    y: float


@dataclass(frozen=True)
class Network:
    """A built network and what the episodes need to know about it."""

    folder: Path
    net: Path
    routes: Path
    approach_lane: str
    approach_length: float  # m: the car starts at 0 and the stop line is at this position
    junction_length: float  # m: the car's internal lane through the junction
    tls: str | None  # the traffic light's id
    approach_links: tuple[int, ...]  # the light's link indices of the approach
    conflicts: tuple[Conflict, ...]
    error: str = ""  # netconvert's words if the network could not be built


def build_network(world: DriveWorld, folder: Path) -> Network:
    """Write the plain XML of `world` into `folder` and build the net with netconvert.

    A netconvert failure does not raise: the `Network` carries its message in
    `error`, and every episode reports it (a run is counted, never dropped).
    """
    folder.mkdir(parents=True, exist_ok=True)
    r = world.road
    j = world.junction
    minor, major = (1, 2) if j.type != "priority" else (2, 1)
    nodes = [("west", -r.approach, 0.0, "priority"), ("junction", 0.0, 0.0, _NODE_TYPE[j.type]),
             ("east", r.exit, 0.0, "priority"), ("south", 0.0, -r.cross, "priority"),
             ("north", 0.0, r.cross, "priority")]
    edges = [(APPROACH, "west", "junction", minor), (EXIT, "junction", "east", minor),
             ("south_in", "south", "junction", major), ("north_out", "junction", "north", major),
             ("north_in", "north", "junction", major), ("south_out", "junction", "south", major)]
    _write(folder / "world.nod.xml", "nodes", [
        f'<node id="{n}" x="{x:.2f}" y="{y:.2f}" type="{t}"/>' for n, x, y, t in nodes])
    _write(folder / "world.edg.xml", "edges", [
        f'<edge id="{e}" from="{a}" to="{b}" numLanes="1" speed="{r.speed_limit:g}" '
        f'priority="{p}" width="{r.lane_width:g}"/>' for e, a, b, p in edges])
    links = [(APPROACH, EXIT), *CROSS_EDGES.values()]
    _write(folder / "world.con.xml", "connections", [
        f'<connection from="{a}" to="{b}" fromLane="0" toLane="0"/>' for a, b in links])
    net = folder / "world.net.xml"
    routes = folder / "world.rou.xml"
    _write_routes(world, routes)
    base = Network(folder, net, routes, f"{APPROACH}_0", 0.0, 0.0, None, (), ())
    err = _netconvert(["--node-files", "world.nod.xml", "--edge-files", "world.edg.xml",
                       "--connection-files", "world.con.xml", "--no-turnarounds", "true",
                       "--offset.disable-normalization", "true", "-o", net.name], folder)
    if err:
        return _failed(base, err)
    import sumolib

    tls = None
    approach_links: tuple[int, ...] = ()
    if j.type == "traffic_light":
        tls = "junction"
        idx = _link_indices(net)
        approach_links = tuple(sorted(i for (a, _), i in idx.items() if a == APPROACH))
        n = 1 + max(idx.values())
        phases = []
        for p in j.program:
            state = ["r"] * n
            for (a, _), i in idx.items():
                state[i] = _STATE[p.approach if a == APPROACH else p.cross]
            phases.append(f'<phase duration="{p.duration:g}" state="{"".join(state)}"/>')
        _write(folder / "world.tll.xml", "tlLogics", [
            f'<tlLogic id="{tls}" type="static" programID="0" offset="0">', *phases,
            "</tlLogic>"])
        err = _netconvert(["--sumo-net-file", net.name, "--tllogic-files", "world.tll.xml",
                           "-o", net.name], folder)
        if err:
            return _failed(base, err)
    sn = sumolib.net.readNet(str(net), withInternal=True)
    lane = sn.getLane(f"{APPROACH}_0")
    [via] = [c for c in lane.getOutgoing() if c.getTo().getID() == EXIT]
    inner = sn.getLane(via.getViaLaneID())
    (x0, y0), (x1, _) = inner.getShape()[0], inner.getShape()[-1]
    conflicts = []
    for origin, (e_in, _) in CROSS_EDGES.items():
        cross_lane = sn.getLane(f"{e_in}_0")
        cx = cross_lane.getShape()[-1][0]
        if min(x0, x1) <= cx <= max(x0, x1):
            conflicts.append(Conflict(origin, cx - x0, cx, y0))
    return Network(folder, net, routes, f"{APPROACH}_0", lane.getLength(), inner.getLength(),
                   tls, approach_links, tuple(conflicts))


def _failed(base: Network, err: str) -> Network:
    return Network(base.folder, base.net, base.routes, base.approach_lane, 0.0, 0.0, None, (),
                   (), error=err)


def _write(path: Path, root: str, lines: list[str]) -> None:
    body = "".join(f"  {line}\n" for line in lines)
    path.write_text(f"<{root}>\n{body}</{root}>\n", encoding="utf-8")


def _netconvert(args: list[str], folder: Path) -> str:
    """Run netconvert in `folder`; its error lines if it fails, else ''."""
    cmd = [str(sumo.tool("netconvert")), "--xml-validation", "never", "--no-warnings", "true",
           *args]
    try:
        done = subprocess.run(cmd, cwd=folder, capture_output=True, text=True,
                              env=sumo.environment(), timeout=120, check=False)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise SumoError(f"netconvert could not run: {exc}") from None
    if done.returncode == 0:
        return ""
    lines = [ln.strip() for ln in (done.stderr + done.stdout).splitlines()
             if ln.startswith("Error")]
    return "netconvert failed: " + ("; ".join(lines) or f"exit {done.returncode}")


def _link_indices(net: Path) -> dict[tuple[str, str], int]:
    """(from edge, to edge) -> the traffic light's link index, as netconvert numbered them."""
    import xml.etree.ElementTree as ET

    out = {}
    for c in ET.parse(net).getroot().iter("connection"):
        if c.get("tl") and c.get("linkIndex") is not None:
            out[(c.get("from", ""), c.get("to", ""))] = int(c.get("linkIndex", "0"))
    return out


def _write_routes(world: DriveWorld, path: Path) -> None:
    v = world.vehicle
    r = world.road
    lines = [
        f'<vType id="ego" vClass="passenger" length="{v.length:g}" accel="{v.accel:g}" '
        f'decel="{v.max_decel:g}" emergencyDecel="{v.max_decel:g}" sigma="0" '
        f'maxSpeed="{r.speed_limit:g}" speedFactor="1" minGap="2.5"/>',
        '<vType id="crossing" vClass="passenger" length="4.5" accel="2.6" decel="4.5" '
        'sigma="0.5" minGap="2.5"/>',
        f'<route id="ego_route" edges="{APPROACH} {EXIT}"/>',
    ]
    for origin, (e_in, e_out) in CROSS_EDGES.items():
        lines.append(f'<route id="{origin}_route" edges="{e_in} {e_out}"/>')
    items = [(world.depart, f'<vehicle id="{EGO}" type="ego" route="ego_route" '
                            f'depart="{world.depart:g}" departPos="0" '
                            f'departSpeed="{r.speed_limit:g}" departLane="0"/>')]
    for i, f in enumerate(world.traffic):
        speed = "max" if f.speed is None else f"{f.speed:g}"
        rate = f.vehs_per_hour / 3600.0
        items.append((f.begin, f'<flow id={quoteattr(f"{f.origin}{i}")} type="crossing" '
                               f'route="{f.origin}_route" begin="{f.begin:g}" end="{f.end:g}" '
                               f'period="exp({rate:.9g})" departSpeed="{speed}" '
                               'departLane="0"/>'))
    items.sort(key=lambda x: x[0])
    _write(path, "routes", lines + [line for _, line in items])
