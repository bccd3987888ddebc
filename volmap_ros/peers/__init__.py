"""The peer networks of the paper's comparison (SqueezeSeg, PointNet++): one layer above core.

Each peer projects the fused points its own way, runs its network and brings the classes back
to the points (:class:`volmap_ros.peers.base.PeerNet`).
"""
