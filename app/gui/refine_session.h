#pragma once
// The Refiner seen by the GUI's StepWorker: one step() = one refinement
// iteration (thesis §4.2), publishing the iteration's immutable snapshot.
#include <atomic>
#include <memory>

#include "core/refine/refiner.h"

namespace urbanvoro::gui {

class RefineSession {
 public:
  using Item = std::shared_ptr<const RefinementSnapshot>;
  /// `domain` must stay alive as long as the session (the Scene holds it).
  /// `cancel` (may be null) interrupts a running step: Refiner::step then
  /// throws Cancelled and is back at the previous iteration (nothing lost).
  RefineSession(std::shared_ptr<const Domain> domain, const CaseConfig& config,
                const std::atomic<bool>* cancel = nullptr)
      : domain_(std::move(domain)), refiner_(*domain_, config), cancel_(cancel) {}
  Item step() {
    refiner_.step(cancel_);
    return refiner_.snapshot();
  }
  bool finished() const { return refiner_.finished(); }

 private:
  std::shared_ptr<const Domain> domain_;
  Refiner refiner_;
  const std::atomic<bool>* cancel_;
};

}  // namespace urbanvoro::gui
