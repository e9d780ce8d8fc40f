"""The suite's own schedule: pytest-xdist's loadgroup scopes, slowest first by the stored
durations (tests/conftest.py)."""
import conftest


def test_stored_durations_sum_a_group_under_its_name_and_keep_a_lone_test_by_its_id(tmp_path):
    stored = tmp_path / "durations.txt"
    stored.write_text(
        "# a header line of many words is not a duration\n"
        "=== slowest 3 durations ===\n"
        "120.50s setup    tests/test_a.py::test_one@tier_two\n"
        "3.25s call     tests/test_a.py::test_two[x]@tier_two\n"
        "60.00s call     tests/test_b.py::test_alone[a@b]\n"
        "1.00s call     tests/test_c.py::test_spaced[a b]@quick\n")
    assert conftest.stored_seconds(str(stored)) == {
        "tier_two": 123.75, "tests/test_b.py::test_alone[a@b]": 60.0}


def test_the_committed_durations_name_the_slowest_scopes():
    seconds = conftest.stored_seconds()
    assert len(seconds) >= 10 and max(seconds.values()) > 60
