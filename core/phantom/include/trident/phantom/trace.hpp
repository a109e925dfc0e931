#pragma once
// (filled in by the trace generator)
namespace trident::phantom {}
