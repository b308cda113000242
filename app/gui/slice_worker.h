#pragma once
// The Voronoi cross-section of a large mesh, computed off the UI thread
// (DESIGN.md threading model). Dragging the slice plane asks for a new section
// every frame; at a million cells one takes ~70 ms of CPU even with the face
// hierarchy (core/voronoi/slice.h), so computing it on the UI thread froze the
// window while the plane moved. Here the UI thread only posts the plane and
// collects finished sections: a request replaces any request that has not
// started (only the latest plane matters while dragging), and the section
// shown is always the newest one finished, so the cut follows the plane with
// at most one section's delay and the window never waits for it.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "app/gui/mesh_job.h"
#include "core/voronoi/slice.h"

namespace urbanvoro::gui {

class SliceWorker {
 public:
  struct Result {
    std::uint64_t request = 0;  // the id request() returned for it
    MeshSlice polygons;
  };
  SliceWorker() = default;
  /// Waits for the section in progress (one section; the thread then ends).
  ~SliceWorker();
  SliceWorker(const SliceWorker&) = delete;
  SliceWorker& operator=(const SliceWorker&) = delete;

  /// Asks for the section of `mesh` by `plane` and returns its id (increasing).
  /// A request not yet started is dropped in favour of this one. The mesh is
  /// kept alive until its section is done, whatever the UI does meanwhile.
  std::uint64_t request(std::shared_ptr<const BuiltMesh> mesh, const SlicePlane& plane);
  /// Forgets a request not yet started (the slice was turned off, the mesh
  /// replaced); a section in progress still finishes and is then discarded.
  void drop_pending();
  /// The newest section finished since the last call, if any.
  std::optional<Result> take();
  /// A request is waiting or being computed.
  bool busy() const;
  /// Blocks until nothing is waiting or being computed (scripts and tests).
  void wait_idle();
  /// Sections computed so far (a dragged plane computes fewer than it requests).
  std::uint64_t computed() const;

 private:
  void loop();
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::shared_ptr<const BuiltMesh> mesh_;  // the pending request
  SlicePlane plane_;
  std::uint64_t pending_ = 0;  // id of the pending request; 0: none
  bool computing_ = false;
  std::uint64_t last_id_ = 0;
  std::uint64_t computed_ = 0;
  std::uint64_t discard_upto_ = 0;  // sections of requests up to this id are not shown
  std::optional<Result> result_;
  bool stop_ = false;
  std::thread thread_;  // started by the first request
};

}  // namespace urbanvoro::gui
