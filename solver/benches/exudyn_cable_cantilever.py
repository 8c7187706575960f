"""The cable-cantilever problem of samples/cases/cable_cantilever.toml in Exudyn, for a
whole-process timing comparison with `icada run` (not part of CI).

30 ANCFCable2D elements, L = 1 m, 0.01 x 0.01 m steel (E = 2e11 Pa, rho = 7800 kg/m^3),
clamped (x, y and slope y of the first node), gravity -9.81 m/s^2 along y, from rest,
1 s at h = 1e-3 s with generalized-alpha (rho_inf = 0.905, the spectral radius of
HHT alpha = -0.05). Prints the tip position at t = 1 s.

    python3 solver/benches/exudyn_cable_cantilever.py [N [TOL]]   # N elements (default 30),
                                                                  # Newton tolerance (1e-6)
    icada run samples/cases/cable_cantilever_gen_alpha.toml --json   # the same scheme in icada

Exudyn's sparse solver (EigenSparse) is used; the script prints the tip position, the
in-process solve time (SolveDynamic only) and Exudyn's own statistics (Newton iterations).
For N != 30 change `elements = 30` in the icada sample to compare, and for TOL its
`[dynamics] tolerance` (at N = 300 Exudyn's Newton stalls near t = 0.155 s with 1e-6; 1e-4
runs).

The figures depend on Exudyn's version (issue 17's notes use 1.13.6 from PyPI; 1.11.0 ran
the 300-element case about 4x slower), and the same tolerance number is not the same
accuracy: Exudyn's tip moves by ~1e-6 m between its tolerances 1e-4 and 1e-5, icada's by
~1e-8 m between 1e-4 and 1e-10, so compare the printed tip with icada's converged one.
"""
import sys
import time
import exudyn as exu
from exudyn.itemInterface import (NodePointGround, NodePoint2DSlope1, ObjectANCFCable2D,
                                  MarkerNodeCoordinate, ObjectConnectorCoordinate,
                                  MarkerBodyMass, LoadMassProportional)

n = int(sys.argv[1]) if len(sys.argv) > 1 else 30
L, E, rho, h, w = 1.0, 2.0e11, 7800.0, 0.01, 0.01
A, I = h * w, w * h**3 / 12.0
l = L / n
SC = exu.SystemContainer()
mbs = SC.AddSystem()
ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
nodes = [mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=[i * l, 0, 1, 0])) for i in range(n + 1)]
cables = [mbs.AddObject(ObjectANCFCable2D(physicsLength=l, physicsMassPerLength=rho * A,
                                          physicsBendingStiffness=E * I, physicsAxialStiffness=E * A,
                                          nodeNumbers=[nodes[i], nodes[i + 1]])) for i in range(n)]
for c in (0, 1, 3):
    m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=c))
    mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[m_ground, m]))
for body in cables:
    mm = mbs.AddMarker(MarkerBodyMass(bodyNumber=body))
    mbs.AddLoad(LoadMassProportional(markerNumber=mm, loadVector=[0, -9.81, 0]))
mbs.Assemble()
s = exu.SimulationSettings()
s.timeIntegration.endTime = 1.0
s.timeIntegration.numberOfSteps = 1000
s.timeIntegration.generalizedAlpha.spectralRadius = 0.905
s.timeIntegration.newton.relativeTolerance = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-6
s.timeIntegration.verboseMode = 1
s.linearSolverType = exu.LinearSolverType.EigenSparse
s.solutionSettings.writeSolutionToFile = False
s.displayComputationTime = False
start = time.perf_counter()
exu.SolveDynamic(mbs, s)
solve_s = time.perf_counter() - start
print(list(mbs.GetNodeOutput(nodes[-1], exu.OutputVariableType.Position)))
print(f"solve time {solve_s:.4f} s")
