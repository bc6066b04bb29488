#pragma once

#include "tipflow/sequence_io/detections.hpp"
#include "tipflow/sequence_io/error.hpp"
#include "tipflow/sequence_io/estimate.hpp"
#include "tipflow/sequence_io/sequence.hpp"
#include "tipflow/sequence_io/sequence_writer.hpp"
