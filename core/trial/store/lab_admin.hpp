#pragma once
// Administering a PostgreSQL lab store: the database several rig PCs push their finished trials into
// and analysts read (TrialStore::open with a postgresql:// location, pg_backend.cpp). Creating the
// store and its users is an explicit admin action (rrf-trial lab-init, lab-add-user), never a side
// effect of opening it. The schema and the roles are described in core/trial/store/lab_schema.cpp.
//
// Locations are those TrialStore::open takes: a postgresql:// or postgres:// URI or a libpq key=value
// connection string, without a password (refused: passwords belong in ~/.pgpass or a service file).
// Every function throws TrialStoreError naming the store.
#include <string>
#include <string_view>

namespace rrf {

// Creates the lab store in the (empty) database at location: its tables, the cluster-wide group roles
// rrf_operator, rrf_analyst and rrf_admin when missing, their grants and row-level security. Needs a
// role that may create tables in the database and create roles (a superuser, or the database owner
// with CREATEROLE). On a store of this build's version it applies the grants and policies again and
// changes nothing else. Refuses (ForeignDatabase) a database holding tables that are not the lab
// store's, and (NewerSchema) a store of a newer version.
void initLabStore(const std::string& location);

enum class LabRole {
  Operator,  // pushes trials recorded on a rig; edits the notes and tags (but 'golden') of its own trials
  Analyst,   // reads everything; sets and clears the tag 'golden' on any trial
  Admin,     // everything: deletes trials, edits any trial, adds users
};

// "rrf_operator" | "rrf_analyst" | "rrf_admin": the group role a user of that role is a member of.
std::string labRoleName(LabRole role);

// Makes `user` a member of the role's group, creating it as a login role without a password when it
// does not exist (its password is then set with psql's \password, by the user or an admin). An admin
// also gets CREATEROLE, to add users in turn. The name must match [a-z_][a-z0-9_]{0,62} and not start
// with "pg_" (InvalidArgument otherwise). Needs a role with CREATEROLE.
void addLabUser(const std::string& location, std::string_view user, LabRole role);

}  // namespace rrf
