// The only translation unit that includes ITK (see itk_bridge.hpp).
#include "itk_bridge.hpp"

#include <algorithm>

#include <itkCenteredTransformInitializer.h>
#include <itkCommand.h>
#include <itkImage.h>
#include <itkImageMaskSpatialObject.h>
#include <itkImageRegistrationMethodv4.h>
#include <itkMattesMutualInformationImageToImageMetricv4.h>
#include <itkRegistrationParameterScalesFromPhysicalShift.h>
#include <itkRegularStepGradientDescentOptimizerv4.h>
#include <itkVersorRigid3DTransform.h>

namespace trident::postop_evaluation::detail {
namespace {

using Image = itk::Image<float, 3>;
using MaskImage = itk::Image<unsigned char, 3>;
using Transform = itk::VersorRigid3DTransform<double>;
using Optimizer = itk::RegularStepGradientDescentOptimizerv4<double>;
using Metric = itk::MattesMutualInformationImageToImageMetricv4<Image, Image>;
using Registration = itk::ImageRegistrationMethodv4<Image, Image, Transform>;
using MaskObject = itk::ImageMaskSpatialObject<3>;
using Scales = itk::RegistrationParameterScalesFromPhysicalShift<Metric>;

std::size_t count(const PlainVolume& v) {
    return static_cast<std::size_t>(v.dims[0]) * static_cast<std::size_t>(v.dims[1]) * static_cast<std::size_t>(v.dims[2]);
}

template <class TImage>
typename TImage::Pointer makeImage(const PlainVolume& v) {
    auto image = TImage::New();
    typename TImage::RegionType region;
    typename TImage::SizeType size;
    typename TImage::SpacingType spacing;
    typename TImage::PointType origin;
    typename TImage::DirectionType direction;
    for (unsigned d = 0; d < 3; ++d) {
        size[d] = static_cast<itk::SizeValueType>(v.dims[d]);
        spacing[d] = v.spacing[d];
        origin[d] = v.origin[d];
        for (unsigned e = 0; e < 3; ++e) direction(d, e) = v.direction[3 * d + e];
    }
    region.SetSize(size);
    image->SetRegions(region);
    image->SetSpacing(spacing);
    image->SetOrigin(origin);
    image->SetDirection(direction);
    image->Allocate();
    return image;
}

Image::Pointer intensityImage(const PlainVolume& v) {
    auto image = makeImage<Image>(v);
    float* out = image->GetBufferPointer();
    for (std::size_t i = 0, n = count(v); i < n; ++i) out[i] = static_cast<float>(v.voxels[i]);
    return image;
}

Image::Pointer weightImage(const PlainVolume& v, const std::vector<float>& w) {
    auto image = makeImage<Image>(v);
    std::copy(w.begin(), w.end(), image->GetBufferPointer());
    return image;
}

MaskObject::Pointer validMask(const PlainVolume& v) {
    auto image = makeImage<MaskImage>(v);
    unsigned char* out = image->GetBufferPointer();
    for (std::size_t i = 0, n = count(v); i < n; ++i) out[i] = v.excluded[i] ? 0 : 1;
    auto mask = MaskObject::New();
    mask->SetImage(image);
    mask->Update();
    return mask;
}

PlainRigid toPlain(const Transform& t) {
    PlainRigid p;
    const auto r = t.GetMatrix();
    const auto o = t.GetOffset();
    for (unsigned i = 0; i < 3; ++i) {
        for (unsigned j = 0; j < 3; ++j) p.matrix[3 * i + j] = r(i, j);
        p.offset[i] = o[i];
    }
    return p;
}

void setFromPlain(Transform& t, const PlainRigid& p, const double centre[3]) {
    Transform::InputPointType c;
    for (unsigned d = 0; d < 3; ++d) c[d] = centre[d];
    t.SetIdentity();
    t.SetCenter(c);
    Transform::MatrixType r;
    for (unsigned i = 0; i < 3; ++i)
        for (unsigned j = 0; j < 3; ++j) r(i, j) = p.matrix[3 * i + j];
    t.SetMatrix(r, 1e-6);
    // x' = R (x - c) + c + T = R x + offset, so T = offset - c + R c.
    Transform::OutputVectorType tv;
    for (unsigned i = 0; i < 3; ++i) {
        double rc = 0.0;
        for (unsigned j = 0; j < 3; ++j) rc += p.matrix[3 * i + j] * centre[j];
        tv[i] = p.offset[i] - centre[i] + rc;
    }
    t.SetTranslation(tv);
}

struct Context {
    ItkOutcome* out;
    Registration* reg;
    Optimizer* opt;
    Transform* t;
    unsigned levels;
    const ItkSettings* settings;
};

// At the start of every level (the optimiser still holds the previous level's numbers).
void onLevel(itk::Object*, const itk::EventObject&, void* data) {
    auto* c = static_cast<Context*>(data);
    const auto level = static_cast<unsigned>(c->reg->GetCurrentLevel());
    if (level > 0) {
        c->out->level_metrics.push_back(c->opt->GetValue());
        c->out->level_iterations.push_back(static_cast<int>(c->opt->GetCurrentIteration()));
    }
    if (level + 1 == c->levels) c->out->last_level_start = toPlain(*c->t);
    // The first step shrinks with the level's voxels: a full-resolution level that starts with the coarse
    // level's step can leave the basin the coarse levels found.
    const auto& s = *c->settings;
    c->opt->SetLearningRate(s.learning_rate * s.shrink_factors[level] / s.shrink_factors.front());
}

}  // namespace

PlainRigid momentsInitialisation(const PlainVolume& fixed, const std::vector<float>& fixed_weight,
                                 const PlainVolume& moving, const std::vector<float>& moving_weight) {
    auto transform = Transform::New();
    auto initializer = itk::CenteredTransformInitializer<Transform, Image, Image>::New();
    initializer->SetTransform(transform);
    initializer->SetFixedImage(weightImage(fixed, fixed_weight));
    initializer->SetMovingImage(weightImage(moving, moving_weight));
    initializer->MomentsOn();
    initializer->InitializeTransform();
    return toPlain(*transform);
}

ItkOutcome registerItk(const PlainVolume& fixed, const PlainVolume& moving, const PlainRigid& initial,
                       const ItkSettings& s) {
    auto transform = Transform::New();
    setFromPlain(*transform, initial, s.rotation_centre);

    auto metric = Metric::New();
    metric->SetNumberOfHistogramBins(static_cast<itk::SizeValueType>(s.histogram_bins));
    metric->SetUseMovingImageGradientFilter(false);
    metric->SetUseFixedImageGradientFilter(false);
    metric->SetFixedImageMask(validMask(fixed));
    metric->SetMovingImageMask(validMask(moving));

    auto scales = Scales::New();
    scales->SetMetric(metric);
    auto optimizer = Optimizer::New();
    optimizer->SetScalesEstimator(scales);
    optimizer->SetDoEstimateLearningRateOnce(false);
    optimizer->SetDoEstimateLearningRateAtEachIteration(false);
    optimizer->SetLearningRate(s.learning_rate);
    optimizer->SetMinimumStepLength(s.min_step);
    optimizer->SetRelaxationFactor(0.5);
    optimizer->SetGradientMagnitudeTolerance(1e-8);
    optimizer->SetNumberOfIterations(static_cast<itk::SizeValueType>(s.max_iterations));
    optimizer->SetReturnBestParametersAndValue(false);

    auto registration = Registration::New();
    registration->SetFixedImage(intensityImage(fixed));
    registration->SetMovingImage(intensityImage(moving));
    registration->SetMetric(metric);
    registration->SetOptimizer(optimizer);
    registration->SetInitialTransform(transform);
    registration->InPlaceOn();
    const auto levels = static_cast<unsigned>(s.shrink_factors.size());
    registration->SetNumberOfLevels(levels);
    Registration::ShrinkFactorsArrayType shrink(levels);
    Registration::SmoothingSigmasArrayType sigmas(levels);
    for (unsigned l = 0; l < levels; ++l) {
        shrink[l] = static_cast<unsigned>(s.shrink_factors[l]);
        sigmas[l] = s.smoothing_sigmas_mm[l];
    }
    registration->SetShrinkFactorsPerLevel(shrink);
    registration->SetSmoothingSigmasPerLevel(sigmas);
    registration->SmoothingSigmasAreSpecifiedInPhysicalUnitsOn();
    registration->SetMetricSamplingStrategy(Registration::MetricSamplingStrategyEnum::RANDOM);
    // The same number of samples at every level: the fraction grows with the square of the shrink factor.
    Registration::MetricSamplingPercentageArrayType fractions(levels);
    for (unsigned l = 0; l < levels; ++l) {
        fractions[l] = std::min(1.0, s.sampling_fraction * s.shrink_factors[l] * s.shrink_factors[l]);
    }
    registration->SetMetricSamplingPercentagePerLevel(fractions);
    registration->MetricSamplingReinitializeSeed(static_cast<int>(s.seed));

    ItkOutcome out;
    Context ctx{&out, registration.GetPointer(), optimizer.GetPointer(), transform.GetPointer(), levels, &s};
    auto observer = itk::CStyleCommand::New();
    observer->SetClientData(&ctx);
    observer->SetCallback(&onLevel);
    registration->AddObserver(itk::MultiResolutionIterationEvent(), observer);
    try {
        registration->Update();
    } catch (const itk::ExceptionObject& e) {
        out.error = e.GetDescription();
        return out;
    }
    out.level_metrics.push_back(optimizer->GetValue());
    out.level_iterations.push_back(static_cast<int>(optimizer->GetCurrentIteration()));
    out.transform = toPlain(*transform);
    out.metric = optimizer->GetValue();
    out.stop_condition = optimizer->GetStopConditionDescription();
    using Stop = itk::StopConditionObjectToObjectOptimizerEnum;
    const auto stop = optimizer->GetStopCondition();
    out.converged = stop == Stop::STEP_TOO_SMALL || stop == Stop::GRADIENT_MAGNITUDE_TOLEARANCE ||
                    stop == Stop::CONVERGENCE_CHECKER_PASSED;
    return out;
}

}  // namespace trident::postop_evaluation::detail
