// Uses the installed client SDK: builds a request from a motion and asks a
// server (none is running: the health check must fail with UNAVAILABLE).
#include <cstdio>

#include "client/client.h"
#include "client/motion_proto.h"
#include "model/motion/motion.h"

int main(int argc, char** argv) {
  motionedit::motion::Motion m = motionedit::motion::Motion::Zeros(10, 30.0);
  motionedit::v1::Motion wire = motionedit::client::MotionToProto(m);
  motionedit::client::ClientOptions o;
  o.target = argc > 1 ? argv[1] : "127.0.0.1:1";
  o.max_attempts = 1;
  auto client = motionedit::client::Client::Create(o);
  if (!client.ok()) return 3;
  motionedit::client::CallOptions call;
  call.timeout_s = 2;
  absl::Status health = (*client)->Health("", call);
  std::printf("frames %d poses %d health %s\n", wire.num_frames(), wire.poses_size(),
              absl::StatusCodeToString(health.code()).c_str());
  return wire.poses_size() == 660 ? 0 : 4;
}
