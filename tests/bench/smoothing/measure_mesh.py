#!/usr/bin/python3
# Surface smoothing (thesis 4.2.4) against none, on the final mesh: meshes
# every plc/ (but fandisk) and city4cfd/ surface with the automatic sizing and
# both samples with their case files, once per value of
# refinement.smoothing_iterations in SWEEPS, and prints report.json's figures
# (the table in core/refine/refiner.h). A benchmark, not a test (~2 minutes):
#   SWEEPS="0 2" [CASES="cube part"] [BUILD=build] [OUT=/tmp/smoothing] \
#     tests/bench/smoothing/measure_mesh.py
import json, os, subprocess, sys, time
root = os.path.realpath(os.path.join(os.path.dirname(__file__), '..', '..', '..'))
data = os.path.realpath(root + '/../shared/data')
build = os.path.join(root, os.environ.get('BUILD', 'build'))
work = os.environ.get('OUT', '/tmp/smoothing')
os.makedirs(work, exist_ok=True)
sweeps = [int(x) for x in os.environ.get('SWEEPS', '0 2').split()]
cases = []
for f in ['plc/cube.off', 'plc/sphere966.off', 'plc/cube-meshed.off', 'plc/cross.off', 'plc/part.off',
          'plc/u.off', 'plc/oblong.off', 'plc/joint.off', 'city4cfd/single_building.obj',
          'city4cfd/box_building_water.obj', 'city4cfd/block_3x3_water.obj']:
    cases.append((os.path.basename(f), {'input': data + '/' + f}))
for s in ['single_block', 'two_buildings']:
    c = json.load(open(f'{root}/assets/samples/{s}/case.json'))
    c['input'] = f'{root}/assets/samples/{s}/' + c['input']
    cases.append((s + '(case)', c))
only = os.environ.get('CASES')
if only: cases = [c for c in cases if any(o in c[0] for o in only.split())]
print('%-22s %3s %4s %4s %7s %7s %7s %7s %6s %6s' % ('case', 'sw', 'conv', 'it', 'tris', 'cells', 'maxNO', 'meanNO', 'maxSk', 'sec'))
for name, c in cases:
    for s in sweeps:
        c = dict(c)
        c['refinement'] = dict(c.get('refinement', {}))
        c['refinement']['smoothing_iterations'] = s
        cf = os.path.join(work, f'case_{name}_{s}.json'.replace('(', '_').replace(')', ''))
        json.dump(c, open(cf, 'w'))
        out = cf[:-5]
        t0 = time.time()
        p = subprocess.run([build + '/bin/urbanvoro', 'mesh', cf, '-o', out, '-q', '--threads', '2'],
                           capture_output=True, text=True)
        sec = time.time() - t0
        try:
            r = json.load(open(out + '/report.json'))
            q = r.get('quality', {}); rf = r['refinement']; m = r.get('mesh', {})
            print('%-22s %3d %4s %4d %7d %7d %7.2f %7.2f %6.3f %6.1f' % (name, s, 'yes' if rf['converged'] else 'NO', rf['iterations'], rf['surface_triangles'], m.get('cells', 0), q.get('max_non_orthogonality_deg', -1), q.get('mean_non_orthogonality_deg', -1), q.get('max_skewness', -1), sec), flush=True)
        except Exception as e:
            print(name, s, 'rc', p.returncode, p.stderr[-300:].replace('\n', ' '), flush=True)
