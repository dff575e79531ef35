#include "lfd/cluster/zmq_context.h"

namespace lfd {

zmq::context_t& ZmqContext() {
  static zmq::context_t context(1);
  return context;
}

}  // namespace lfd
