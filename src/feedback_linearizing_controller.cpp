#include "supercav/feedback_linearizing_controller.hpp"

namespace supercav {

template class FeedbackLinearizingLaw<double>;
template class FeedbackLinearizingLaw<Batch>;

}  // namespace supercav
