/* skytrain — lateral ride dynamics of suspended cabins.
 * The umbrella header: include this, link with pkg-config skytrain. */
#ifndef SKYTRAIN_H
#define SKYTRAIN_H

#include "skytrain/error.h"
#include "skytrain/params.h"
#include "skytrain/response.h"
#include "skytrain/statespace.h"
#include "skytrain/eigen.h"
#include "skytrain/expm.h"
#include "skytrain/simulate.h"
#include "skytrain/parse.h"
#include "skytrain/config.h"
#include "skytrain/io.h"
#include "skytrain/plot.h"
#include "skytrain/spectrum.h"
#include "skytrain/rms.h"
#include "skytrain/profile.h"
#include "skytrain/welch.h"
#include "skytrain/measure.h"
#include "skytrain/track.h"
#include "skytrain/weighting.h"
#include "skytrain/comfort.h"
#include "skytrain/map.h"
#include "skytrain/model.h"
#include "skytrain/lyapunov.h"

#endif
