#include "model/student.hpp"

#include <stdexcept>

#include "tensor/module_state.hpp"

namespace come::model {

CcditConfig studentConfig(const CcditConfig& teacher) {
    CcditConfig c = teacher;
    c.guidanceInput = true;
    return c;
}

Ccdit makeStudent(const Ccdit& teacher) {
    Ccdit student(studentConfig(teacher->config()));
    for (const std::string& name : copyMatchingState(*teacher, *student))
        if (name.rfind("guidance_embed.", 0) != 0)
            throw std::runtime_error("student: the teacher has no parameter " + name);
    const torch::Tensor reference = teacher->parameters().front();
    student->to(reference.device(), reference.scalar_type());
    return student;
}

}  // namespace come::model
