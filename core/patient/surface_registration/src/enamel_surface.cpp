// The VTK half of the enamel surface (steps 4-6 of enamel_surface.hpp): iso-surface, tooth labels
// and the closest-point locator. The only translation unit that includes VTK.
#include "trident/surface_registration/enamel_surface.hpp"

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkGenericCell.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "segmentation.hpp"
#include "trident/registration/refusal.hpp"
#include "trident/sdk/errors.hpp"

namespace trident::surface_registration {

struct EnamelSurface::Impl {
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector3d> normals;
    std::vector<Eigen::Vector3i> triangles;
    std::vector<int> triangle_components;
    std::vector<ToothComponent> components;
    std::vector<std::string> rejected;
    double threshold_hu = 0.0;
    double level_hu = 0.0;
    double seconds = 0.0;
    vtkSmartPointer<vtkPolyData> mesh;
    vtkSmartPointer<vtkStaticCellLocator> locator;
};

namespace {

const EnamelSurface::Impl& emptyImpl() {
    static const EnamelSurface::Impl impl;
    return impl;
}

// Index (within the box) of the nearest tooth voxel within radius_mm of `c` (box index coordinates),
// or -1.
int nearestToothLabel(const detail::Segmentation& seg, const Eigen::Vector3d& c, const Eigen::Matrix3d& a,
                      const Eigen::Vector3i& reach, double radius_mm) {
    const Eigen::Vector3i r = c.array().round().cast<int>();
    double best = radius_mm * radius_mm;
    int label = -1;
    for (int k = std::max(0, r.z() - reach.z()); k <= std::min(seg.box_dims.z() - 1, r.z() + reach.z()); ++k)
        for (int j = std::max(0, r.y() - reach.y()); j <= std::min(seg.box_dims.y() - 1, r.y() + reach.y()); ++j)
            for (int i = std::max(0, r.x() - reach.x()); i <= std::min(seg.box_dims.x() - 1, r.x() + reach.x());
                 ++i) {
                const int l = seg.labels[seg.index(i, j, k)];
                if (l == 0) continue;
                const double d2 = (a * (Eigen::Vector3d(i, j, k) - c)).squaredNorm();
                if (d2 <= best) best = d2, label = l - 1;
            }
    return label;
}

}  // namespace

EnamelSurface::EnamelSurface() = default;
EnamelSurface::~EnamelSurface() = default;
EnamelSurface::EnamelSurface(const EnamelSurface&) = default;
EnamelSurface& EnamelSurface::operator=(const EnamelSurface&) = default;
EnamelSurface::EnamelSurface(EnamelSurface&&) noexcept = default;
EnamelSurface& EnamelSurface::operator=(EnamelSurface&&) noexcept = default;

const std::vector<Eigen::Vector3d>& EnamelSurface::points() const { return (impl_ ? *impl_ : emptyImpl()).points; }
const std::vector<Eigen::Vector3d>& EnamelSurface::normals() const { return (impl_ ? *impl_ : emptyImpl()).normals; }
const std::vector<Eigen::Vector3i>& EnamelSurface::triangles() const {
    return (impl_ ? *impl_ : emptyImpl()).triangles;
}
const std::vector<int>& EnamelSurface::triangleComponents() const {
    return (impl_ ? *impl_ : emptyImpl()).triangle_components;
}
int EnamelSurface::teeth() const { return static_cast<int>(components().size()); }
const std::vector<ToothComponent>& EnamelSurface::components() const {
    return (impl_ ? *impl_ : emptyImpl()).components;
}
const std::vector<std::string>& EnamelSurface::rejected() const { return (impl_ ? *impl_ : emptyImpl()).rejected; }
double EnamelSurface::thresholdHu() const { return (impl_ ? *impl_ : emptyImpl()).threshold_hu; }
double EnamelSurface::surfaceLevelHu() const { return (impl_ ? *impl_ : emptyImpl()).level_hu; }
double EnamelSurface::extractionSeconds() const { return (impl_ ? *impl_ : emptyImpl()).seconds; }

ClosestPoint EnamelSurface::closest(const Eigen::Vector3d& p) const {
    if (!impl_ || impl_->triangles.empty()) throw Error("enamel surface: closest point on an empty surface");
    vtkNew<vtkGenericCell> cell;
    double x[3] = {p.x(), p.y(), p.z()};
    double q[3];
    vtkIdType cell_id = -1;
    int sub_id = 0;
    double d2 = 0.0;
    impl_->locator->FindClosestPoint(x, q, cell, cell_id, sub_id, d2);
    ClosestPoint out;
    out.point = Eigen::Vector3d(q[0], q[1], q[2]);
    out.distance_mm = std::sqrt(d2);
    const auto id = static_cast<std::size_t>(cell_id);
    out.component = impl_->triangle_components[id];
    // Barycentric weights of the closest point in its triangle, then the interpolated normal.
    const Eigen::Vector3i& t = impl_->triangles[id];
    const Eigen::Vector3d& a = impl_->points[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = impl_->points[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = impl_->points[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area2 = n.squaredNorm();
    Eigen::Vector3d w(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
    if (area2 > 0.0) {
        w[0] = (c - b).cross(out.point - b).dot(n) / area2;
        w[1] = (a - c).cross(out.point - c).dot(n) / area2;
        w[2] = 1.0 - w[0] - w[1];
    }
    const Eigen::Vector3d normal = w[0] * impl_->normals[static_cast<std::size_t>(t[0])] +
                                   w[1] * impl_->normals[static_cast<std::size_t>(t[1])] +
                                   w[2] * impl_->normals[static_cast<std::size_t>(t[2])];
    out.normal = normal.norm() > 1e-12 ? normal.normalized() : n.normalized();
    return out;
}

EnamelSurface extractEnamelSurface(const trident::Volume& volume, const EnamelSurfaceOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    // Margin of the processing box: the smoothing kernel, the label margin and two voxels.
    const double min_spacing = volume.spacing.allFinite() && volume.spacing.minCoeff() > 0 ? volume.spacing.minCoeff() : 1.0;
    const int margin_voxels =
        2 + static_cast<int>(std::ceil(std::max(0.0, 4.0 * options.smoothing_sigma_mm + options.surface_margin_mm) /
                                       min_spacing));
    const detail::Segmentation seg = detail::segmentEnamel(volume, options, margin_voxels);

    auto impl = std::make_shared<EnamelSurface::Impl>();
    impl->components = seg.teeth;
    impl->rejected = seg.rejected;
    impl->threshold_hu = options.enamel_threshold_hu;
    impl->level_hu = std::isnan(options.surface_level_hu) ? 0.5 * (seg.median_enamel_hu + options.air_hu)
                                                         : options.surface_level_hu;

    // 4. Iso-surface in box index coordinates (spacing 1, origin 0); mapped to LPS below.
    vtkNew<vtkFloatArray> scalars;
    scalars->SetNumberOfComponents(1);
    scalars->SetArray(const_cast<float*>(seg.smoothed.data()), static_cast<vtkIdType>(seg.smoothed.size()), 1);
    vtkNew<vtkImageData> image;
    image->SetDimensions(seg.box_dims.x(), seg.box_dims.y(), seg.box_dims.z());
    image->SetSpacing(1.0, 1.0, 1.0);
    image->SetOrigin(0.0, 0.0, 0.0);
    image->GetPointData()->SetScalars(scalars);
    vtkNew<vtkFlyingEdges3D> iso;
    iso->SetInputData(image);
    iso->SetValue(0, impl->level_hu);
    iso->ComputeNormalsOn();
    iso->ComputeGradientsOff();
    iso->ComputeScalarsOff();
    iso->Update();
    vtkPolyData* raw = iso->GetOutput();
    vtkDataArray* raw_normals = raw->GetPointData()->GetNormals();
    if (raw->GetNumberOfPolys() == 0 || raw_normals == nullptr) {
        throw ConfigError("enamel surface", "the iso-surface at " + registration::formatNumber(impl->level_hu) +
                                                " HU (surface_level_hu) around the teeth is empty");
    }

    // 5. Keep the triangles beside a tooth, labelled with it; compact the vertices.
    const Eigen::Matrix3d a = volume.direction * volume.spacing.asDiagonal();
    const Eigen::Matrix3d a_inv_t = a.inverse().transpose();
    const Eigen::Vector3d box_origin = volume.origin + a * seg.box_lo.cast<double>();
    const double diag = a.colwise().norm().norm();
    const double radius = std::max(options.surface_margin_mm, diag);
    Eigen::Vector3i reach;
    for (int d = 0; d < 3; ++d) reach[d] = static_cast<int>(std::ceil(radius / volume.spacing[d]));
    const vtkIdType raw_points = raw->GetNumberOfPoints();
    std::vector<int> remap(static_cast<std::size_t>(raw_points), -1);
    vtkCellArray* polys = raw->GetPolys();
    vtkNew<vtkIdList> ids;
    polys->InitTraversal();
    std::vector<int> count(seg.teeth.size(), 0);
    while (polys->GetNextCell(ids)) {
        if (ids->GetNumberOfIds() != 3) continue;
        Eigen::Vector3d v[3];
        for (int c = 0; c < 3; ++c) {
            double p[3];
            raw->GetPoint(ids->GetId(c), p);
            v[c] = Eigen::Vector3d(p[0], p[1], p[2]);
        }
        const int label = nearestToothLabel(seg, (v[0] + v[1] + v[2]) / 3.0, a, reach, radius);
        if (label < 0) continue;
        Eigen::Vector3i tri;
        for (int c = 0; c < 3; ++c) {
            const auto id = static_cast<std::size_t>(ids->GetId(c));
            if (remap[id] < 0) {
                remap[id] = static_cast<int>(impl->points.size());
                impl->points.push_back(box_origin + a * v[c]);
                double n[3];
                raw_normals->GetTuple(ids->GetId(c), n);
                const Eigen::Vector3d nl = a_inv_t * Eigen::Vector3d(n[0], n[1], n[2]);
                impl->normals.push_back(nl.norm() > 0 ? nl.normalized() : Eigen::Vector3d::UnitZ());
            }
            tri[c] = remap[id];
        }
        impl->triangles.push_back(tri);
        impl->triangle_components.push_back(label);
        ++count[static_cast<std::size_t>(label)];
    }
    for (std::size_t t = 0; t < impl->components.size(); ++t) impl->components[t].triangles = count[t];
    if (impl->triangles.empty()) {
        throw ConfigError("enamel surface", "no part of the iso-surface at " +
                                                registration::formatNumber(impl->level_hu) +
                                                " HU lies within surface_margin_mm of a tooth");
    }

    // 6. The locator over the kept triangles.
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(static_cast<vtkIdType>(impl->points.size()));
    for (std::size_t i = 0; i < impl->points.size(); ++i) {
        pts->SetPoint(static_cast<vtkIdType>(i), impl->points[i].data());
    }
    vtkNew<vtkCellArray> cells;
    for (const auto& t : impl->triangles) {
        const vtkIdType tri[3] = {t[0], t[1], t[2]};
        cells->InsertNextCell(3, tri);
    }
    impl->mesh = vtkSmartPointer<vtkPolyData>::New();
    impl->mesh->SetPoints(pts);
    impl->mesh->SetPolys(cells);
    impl->mesh->BuildCells();
    impl->locator = vtkSmartPointer<vtkStaticCellLocator>::New();
    impl->locator->SetDataSet(impl->mesh);
    impl->locator->BuildLocator();
    impl->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    EnamelSurface out;
    out.impl_ = std::move(impl);
    return out;
}

}  // namespace trident::surface_registration
