#pragma once

// Every message type of framework/msg/tipflow_msgs.idl (and messages.hpp),
// once: the type table and the lock-step receivers expand it, so a new
// message type needs one line here.
#define TIPFLOW_DDS_MESSAGES(X) \
  X(Image)                      \
  X(EdgeSet)                    \
  X(TipDetection)               \
  X(HandPose)                   \
  X(JointState)                 \
  X(JointCommand)               \
  X(TipEstimate)                \
  X(ImageTarget)                \
  X(GroundTruth)
