"""Roofs: closed, fully labelled roof shells on footprint faces (the machinery of
:class:`~pgcad.RoofConstruction`).

Every operated face gets **one closed roof Shell** made of new vertices, edges, wires
and faces: the roof surfaces, any vertical gable or wall faces, and a bottom copy of
the face (``Location=Bottom``). With ``overhang == 0`` the roof stands on exactly the
corner points of the face, so :func:`pgcad.ops.fuse.fuse_shells` of an extrusion and
its roof is one closed shell with additive volume.

How each kind is built (``s = tan(pitch)``; the straight skeleton is
``pgcad._core.skeleton_batch``, one call per kind for all footprints):

==============  ==========================================================================
``flat``        a slab of ``height`` (default 0.3): a flat top (``RoofPart=Flat``) and walls.
``skillion``    one plane descending towards ``direction`` (default: the outward normal of
                the longest outer edge, i.e. across the longest side; ``orientation=
                "along"``: along it) through the lowest corner, plus walls up to the plane.
``hipped``      skeleton with all weights 1, height ``s * t``.
``pyramidal``   triangles from every edge to an apex above the centroid, or else above the
                centroid of the footprint's kernel (L and T shapes), when the footprint is
                star-shaped about it and has no hole (height ``s * min`` apex-edge
                distance); otherwise the hipped roof (``RoofFallback=hipped``,
                ``RoofStatus=NotStarShaped``).
``gabled``      skeleton with weight 0 on gable ends (see :func:`gable_edges`).
``half-hipped`` the gabled roof up to half its height, then the hipped roof of the
                wavefront polygon at that height (a second skeleton call): the gable walls
                end at half height under a small hip.
``saltbox``     gabled, with weight 2 (a slope half as steep, so a longer slope) on edges
                facing ``direction`` (default: the outward normal of the longest side).
``mansard``     hipped skeleton, heights remapped piecewise linearly in ``t`` (``pitch``
                below ``0.3 t_max``, ``pitch / 2`` above), faces split along the break.
``gambrel``     the same two-pitch profile (break at ``0.5 t_max``) on the gabled skeleton.
``dome``        hipped skeleton with a quarter-circle profile in 8 bands (height ``t_max``
                by default: a hemisphere over a circle; the bands are the mitred inward
                offsets of the footprint).
``round``       the same quarter-circle profile on the gabled skeleton: a barrel vault
                along the ridge (for a rectangle, a half cylinder across the short side).
``onion``       single-ring footprints star-shaped about their centroid: copies of the ring
                scaled about it (a bulb up to 1.16 times wider, then a spire; 8 bands of
                trapezoids and a tip), height 1.9 radii of the circle of equal area;
                other footprints: an onion profile on the hipped skeleton.
==============  ==========================================================================

Profiles are piecewise linear in the skeleton time ``t``; every skeleton face is split
along the iso-lines of the breaks (faces whose ``t`` along the ring rises and falls more
than once are triangulated first), so every face stays planar. Banding, welding, the
validation and the edge classification are batch kernels of the Rust core
(``pgcad._core.band_split``, ``weld_clusters``, ``check_polyhedra``, ``ring_edges``,
``roof_edge_kinds``), one call per kind for all footprints.

``height`` is the highest roof point above the face for every kind: the shape is built
(from ``pitch``, the skeleton, the profile), then scaled along the normal to ``height``.

Fallbacks (``RoofFallback=<kind used>``, ``RoofStatus=<reason>`` on the shell, the values
in :data:`STATUSES`): a roof whose skeleton fails (``RoofStatus=SkeletonFailed``) or whose
result does not validate (closed and consistently oriented, positive volume;
``RoofStatus=Invalid``) is rebuilt as the next simpler kind: half-hipped, gambrel, round,
saltbox -> gabled -> hipped -> flat -> the flat roof of zero thickness; mansard, dome,
onion, pyramidal -> hipped; skillion -> flat. A ``gabled``-family roof with no gable end
found is the hipped roof of its family (``RoofStatus=NoGableEnd``). A footprint whose
mitred overhang self-intersects gets no overhang (``RoofStatus=OverhangDropped``);
consecutive corners closer than the roof's weld radius are merged
(``RoofStatus=MergedCorners``). A skeleton computed after a tiny perturbation has
``RoofStatus=Perturbed`` (it is still the requested kind). A zero ``height`` (at most 1e-6
of the footprint's size) gives a flat roof of zero thickness, its top face on the bottom
face's points (``RoofStatus=ZeroHeight``). Every failure stays with its footprint: no
footprint makes the operation raise.

Labels of created shapes (besides ``Operation``):

* faces: ``Location`` = ``Roof`` (``RoofPart`` = ``Slope`` / ``Gable`` / ``Flat``),
  ``Side`` (``RoofPart=Wall``: vertical walls of skillion and flat roofs) or ``Bottom``;
  ``RingNumber`` / ``SideIndex`` of the footprint edge a face comes from (slopes, gables,
  walls).
* edges: ``Location`` = ``Bottom`` (on the footprint; with ``RingNumber``/``SideIndex``),
  ``Roof`` or ``Side``; ``RoofEdge`` = ``Eave`` (horizontal boundary edge of a slope),
  ``Rake`` (edges of gables, sloped slope-wall edges), ``Ridge`` (horizontal convex),
  ``Hip`` (sloped convex), ``Valley`` (concave), ``Break`` (a pitch change inside one
  skeleton face), ``Seam`` (coplanar splits, triangulation diagonals).
* vertices: ``Location`` = ``Bottom`` (footprint corners, with ``RingNumber``/
  ``SideIndex``) or ``Roof``; wires: ``Location`` like their face.
* shell: ``RoofKind`` (the requested kind), ``RoofFallback``/``RoofStatus`` when used;
  with ``orientation="auto"`` / ``direction="auto"``: ``RoofOrientationReason``
  (``SharedWalls``, ``Annex``, ``Street``, ``Footprint``) and ``RoofOrientation`` /
  ``RoofRidgeAzimuth`` (gabled family) or ``RoofDirection`` (skillion), see
  :mod:`~pgcad.roofs.context`.

Labels of the operated face are copied onto the roof shell and all its faces first.

The package, bottom to top: :mod:`~pgcad.roofs.params` (kinds, defaults, fallback
tables, :class:`Roof`), :mod:`~pgcad.roofs.footprint` (local frames, footprint analysis,
gable ends, overhangs), :mod:`~pgcad.roofs.context` (ridge and downhill direction
from the neighbours and streets), :mod:`~pgcad.roofs.soup` (the roof soup record, welding,
validation), :mod:`~pgcad.roofs.bands` (skeleton, profile bands, half-hips),
:mod:`~pgcad.roofs.kinds` (per-kind builders), :mod:`~pgcad.roofs.assemble` (soup ->
topology and labels) and :mod:`~pgcad.roofs.construct` (:func:`build_roofs`: the
per-kind batches and fallbacks).
"""

from pgcad.roofs.bands import skeleton_available
from pgcad.roofs.construct import build_roofs
from pgcad.roofs.footprint import gable_edges
from pgcad.roofs.params import KINDS, STATUSES, Roof, as_roof

__all__ = [
    "KINDS",
    "STATUSES",
    "Roof",
    "as_roof",
    "build_roofs",
    "gable_edges",
    "skeleton_available",
]
