"""The columns of the arrays that the compiled kernels and the Python around them share, named once.

numba reads a module's integer globals as compile-time constants: a kernel that indexes
``robots[w, r, ANGLE]`` compiles to what ``robots[w, r, 2]`` did.
"""

#: A body's row of a batch's state (``WorldBatch.robots``, ``.resources``; written by ``native``): its pose
#: (position, heading or angle), then its velocity and spin.
X, Y, ANGLE, VX, VY, SPIN = range(6)
#: The columns of a row: the pose's three, then the velocity's.
POSE_WIDTH, STATE_WIDTH = 3, 6
#: A body's row of rotations (``NativeWorlds.rotations``): the cosine and sine of its angle.
COS, SIN = 0, 1
