from omnimanip_cli.perception.naming import object_names, safe_name


def test_names_are_file_safe_unique_and_default_to_the_id():
    assert safe_name("Red Button!") == "red_button"
    assert object_names({1: "cup", 2: "cup", 3: None, 4: "recycling bin"}) == {
        1: "cup", 2: "cup_2", 3: "instance_3", 4: "recycling_bin"}
