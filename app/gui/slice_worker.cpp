#include "app/gui/slice_worker.h"

#include <utility>

namespace urbanvoro::gui {

SliceWorker::~SliceWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    pending_ = 0;
    mesh_.reset();
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::uint64_t SliceWorker::request(std::shared_ptr<const BuiltMesh> mesh, const SlicePlane& plane) {
  std::uint64_t id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    id = ++last_id_;
    mesh_ = std::move(mesh);
    plane_ = plane;
    pending_ = id;
    if (!thread_.joinable()) thread_ = std::thread([this] { loop(); });
  }
  wake_.notify_all();
  return id;
}

void SliceWorker::drop_pending() {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_ = 0;
  mesh_.reset();
  result_.reset();
  discard_upto_ = last_id_;
  if (!computing_) idle_.notify_all();
}

std::optional<SliceWorker::Result> SliceWorker::take() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<Result> r = std::move(result_);
  result_.reset();
  return r;
}

bool SliceWorker::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_ != 0 || computing_;
}

void SliceWorker::wait_idle() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return pending_ == 0 && !computing_; });
}

std::uint64_t SliceWorker::computed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return computed_;
}

void SliceWorker::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || pending_ != 0; });
    if (stop_) return;
    const std::uint64_t id = pending_;
    std::shared_ptr<const BuiltMesh> mesh = std::move(mesh_);
    const SlicePlane plane = plane_;
    pending_ = 0;
    computing_ = true;
    lock.unlock();
    // The mesh is immutable once built (MeshBuildJob publishes it as const),
    // so reading it here while the UI thread draws it needs no lock.
    Result r{id,
             mesh->slice_index ? mesh->slice_index->slice(plane) : slice_mesh(mesh->mesh, plane)};
    mesh.reset();
    lock.lock();
    computing_ = false;
    ++computed_;
    if (id > discard_upto_ && (!result_ || result_->request < id)) result_ = std::move(r);
    if (pending_ == 0) idle_.notify_all();
  }
}

}  // namespace urbanvoro::gui
