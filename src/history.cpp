#include "supercav/history.hpp"

namespace supercav {

template class BasicStateHistory<double>;
template class BasicStateHistory<Batch>;

}  // namespace supercav
