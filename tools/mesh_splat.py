#!/usr/bin/env python3
"""Point-splat picture of a binary PLY mesh with vertex colours (as adf extract writes it),
seen along the first camera of a transforms.json, for a quick look without a mesh viewer.

Usage: tools/mesh_splat.py MESH.ply OUT.ppm TRANSFORMS.json   (oiiotool OUT.ppm -o OUT.png)
"""
import json
import struct
import sys

path=sys.argv[1]; out=sys.argv[2]
data=open(path,'rb').read()
hdr_end=data.index(b'end_header\n')+len(b'end_header\n')
hdr=data[:hdr_end].decode()
nv=int([l for l in hdr.splitlines() if l.startswith('element vertex')][0].split()[2])
V=[]
off=hdr_end
for i in range(nv):
    x,y,z,r,g,b=struct.unpack_from('<fffBBB',data,off); off+=15
    V.append((x,y,z,r,g,b))
# camera centres from transforms.json (c2w, NeRF/OpenGL: camera looks along -z)
T=json.load(open(sys.argv[3]))
cs=[]; ds=[]
for f in T['frames'][:1]:
    m=f['transform_matrix']
    c=(m[0][3],m[1][3],m[2][3]); d=(-m[0][2],-m[1][2],-m[2][2]); up=(m[0][1],m[1][1],m[2][1]); right=(m[0][0],m[1][0],m[2][0])
W,H=480,480
cx=sum(v[0] for v in V)/nv; cy=sum(v[1] for v in V)/nv; cz=sum(v[2] for v in V)/nv
def dot(a,b): return a[0]*b[0]+a[1]*b[1]+a[2]*b[2]
P=[(dot((v[0]-cx,v[1]-cy,v[2]-cz),right), dot((v[0]-cx,v[1]-cy,v[2]-cz),up), dot((v[0]-cx,v[1]-cy,v[2]-cz),d), v[3],v[4],v[5]) for v in V]
xs=sorted(p[0] for p in P); ys=sorted(p[1] for p in P)
lo=min(xs[len(xs)//100],ys[len(ys)//100]); hi=max(xs[-len(xs)//100],ys[-len(ys)//100])
s=(W-20)/(hi-lo)
img=[[(255,255,255)]*W for _ in range(H)]; zb=[[1e30]*W for _ in range(H)]
for p in P:
    u=int((p[0]-lo)*s)+10; v=H-1-(int((p[1]-lo)*s)+10)
    for du in (0,1):
        for dv in (0,1):
            uu,vv=u+du,v+dv
            if 0<=uu<W and 0<=vv<H and p[2]<zb[vv][uu]:
                zb[vv][uu]=p[2]; img[vv][uu]=(p[3],p[4],p[5])
with open(out,'wb') as f:
    f.write(b'P6 %d %d 255\n'%(W,H))
    for row in img:
        f.write(bytes([c for px in row for c in px]))
