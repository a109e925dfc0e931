#pragma once
// (filled in by the postop generator)
namespace trident::phantom {}
