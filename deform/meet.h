#pragma once
// The two sides of a contact brought to meet (issue 17: contact that looks like contact).
// Where the pose carried skin into another part of the mesh, resolving leaves it on its own
// side, but short of the other by a margin: the softness of a crease's press, the clearance
// of the pushes, the pose stage turning the limb away. Implicit skinning (Vaillant et al.
// 2013) stops such skin where the two parts' fields meet, so the sides touch along a contact
// surface. Here each vertex that went in is brought toward the nearest face of the other side
// (one that faces it, beyond two edges of it), until `gap` from it: `step` of the way each
// round (half that where that face moves too). Its move spreads over the skin around it
// (along the mesh, fading out within `spread`, smoothed), so the skin bulges smoothly into
// the contact, and no vertex goes as far as the nearest face beyond two edges of it. A round
// at a time, each judged by the caller (no new face pair, no face turned over, the skin
// whole); where one is refused, the vertices it names stay where they are in the next try.

#include <array>
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace sketchbone::deform {

struct MeetOptions {
  double gap = 0.004;    // limb radii: where a side stops before the other
  double reach = 0.5;    // limb radii: the widest gap closed (wider is not a contact)
  double spread = 0.6;   // limb radii, along the mesh: how far around a vertex its move fades
  double step = 0.5;     // of a gap closed in a round
  int rounds = 8;        // each measures the gaps again and closes what is left of them
  int tries = 4;         // per round: each holds still what the last one's judge named
};

/// The mesh as the meeting walks it: faces' corners, and each vertex's neighbours and faces
/// (compressed rows).
struct MeshGraph {
  const std::vector<std::array<int, 3>>& corners;
  const std::vector<int>& neighbour_start;
  const std::vector<int>& neighbours;
  const std::vector<int>& face_start;
  const std::vector<int>& faces;
};

/// A round's verdict: accepted, or not with the vertices to hold still in the next try.
struct MeetVerdict {
  bool accepted = false;
  std::vector<int> hold;
};
using MeetJudge = std::function<MeetVerdict(const std::vector<Eigen::Vector3d>& positions)>;

struct MeetReport {
  int vertices = 0;       // that went into another part (their gaps are measured)
  int moved = 0;          // vertices the meeting moved
  int rounds = 0;         // rounds kept
  int refused = 0;        // tries the judge refused
  double gap_before = 0;  // median gap of those vertices before and after, in limb radii
  double gap_after = 0;
};

/// Brings the sides of the contact together. `went_in` are the vertices the pose carried
/// into another part (see went_into_another_part); only `movable` ones move. `positions` are
/// updated by the rounds `judge` accepts.
MeetReport meet(const MeshGraph& graph, const std::vector<char>& movable,
                const std::vector<int>& went_in, double radius, const MeetOptions& options,
                const MeetJudge& judge, std::vector<Eigen::Vector3d>& positions);

/// Of `candidates` (vertices near a contact), those that lie behind the nearest face of
/// another side at `positions` (facing them, beyond two edges of them, within `reach`
/// radii): the skin carried into another part of the mesh. Sorted.
std::vector<int> went_into_another_part(const MeshGraph& graph, const std::vector<int>& candidates,
                                        const std::vector<Eigen::Vector3d>& positions,
                                        double radius, double reach);

}  // namespace sketchbone::deform
